#pragma once
/// @file The JSON control messages of the WebSocket protocol (protocol/PROTOCOL.md,
/// the normative text): typed structs with every field's type, range and default,
/// a parser for what clients send that never throws, and serializers for both
/// directions (the server's ready/error; the client's hello/grab/release/model,
/// used by the tests and the load generator). nlohmann::json stays out of this
/// header.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "models/core/pointer.hpp"
#include "models/core/sheet.hpp"
#include "models/registry.hpp"

namespace pageturn::protocol {

/// The protocol version of this build. A hello or model message carrying another
/// "protocol" is refused with ErrorCode::unsupported_protocol; the binary frame
/// header carries it too and decode_frame() refuses any other.
inline constexpr int kProtocolVersion = 1;

/// Largest control (text) message the server accepts, in bytes: the value for
/// websocket::stream::read_message_max. Longer text is refused with too_large.
inline constexpr std::size_t kMaxControlMessageBytes = 4096;

/// Largest |x| and |y| of a grab's pointer, in metres. The pointer is mapped onto
/// the reachable region by the models anyway; this bound only keeps absurd
/// numbers out.
inline constexpr double kMaxPointerCoordinate = 10.0;

/// Typed error codes with stable string names (to_string / error_code_from_string).
/// The numeric values are not part of the protocol; only the names are.
enum class ErrorCode : std::uint8_t {
  bad_json,       ///< text is not a JSON document
  bad_message,    ///< JSON but not an object, no/unknown "type", or a field of the wrong type
  unknown_model,  ///< "model" names none of the eight (models/registry.cpp)
  unknown_paper,  ///< "paper" names no paper stock
  out_of_range,   ///< a number outside its range (or not finite), a bad enum value
  unsupported_protocol,  ///< "protocol" is not kProtocolVersion
  not_cached,            ///< a cache-served model has no cache file for these settings
  not_ready,             ///< grab/release/model before a successful hello
  overloaded,            ///< the session cap is reached; the connection is then closed
  binary_not_expected,   ///< the client sent a binary frame
  too_large,             ///< a text message longer than kMaxControlMessageBytes
  model_failed,          ///< the model refused or failed to pose (the session stays usable)
  internal,              ///< a bug in the server
  too_fast,              ///< hellos or model switches faster than any reader makes them
};

/// Stable name of a code, e.g. "bad_json".
std::string_view to_string(ErrorCode code);
/// The code called @p name, or nullopt.
std::optional<ErrorCode> error_code_from_string(std::string_view name);
/// Every code, in declaration order (for tests and /metrics).
std::span<const ErrorCode> all_error_codes();

/// Vertex encoding of binary geometry frames (the byte value is the frame's
/// `encoding` field).
enum class Encoding : std::uint8_t { f32 = 0, q16 = 1 };
std::string_view to_string(Encoding encoding);  ///< "f32" | "q16"
std::optional<Encoding> encoding_from_string(std::string_view name);

std::string_view to_string(Corner corner);  ///< "bottom" | "top"
std::optional<Corner> corner_from_string(std::string_view name);

/// Where the server's geometry comes from for the selected model.
enum class Source : std::uint8_t { live, cache };
std::string_view to_string(Source source);  ///< "live" | "cache"
std::optional<Source> source_from_string(std::string_view name);

/// The session settings a hello establishes. Every field is optional in the JSON;
/// the defaults below are the protocol's defaults.
struct Hello {
  int protocol = kProtocolVersion;    ///< must equal kProtocolVersion
  std::string model = "cone";         ///< one of model_names()
  Sheet page;                         ///< 0.15 × 0.22 m; validate(Sheet)
  Grid grid;                          ///< [16, 24]; kMinGridSide..kMaxGridSide each
  std::string paper = "office80";     ///< one of paper_stocks()
  Encoding encoding = Encoding::q16;  ///< "f32" | "q16"
};

/// A pointer position: answer with one geometry frame carrying the same seq.
struct Grab {
  std::uint32_t seq = 0;           ///< required, integer 0..2^32-1
  double x = 0;                    ///< required, finite, |x| <= kMaxPointerCoordinate (metres)
  double y = 0;                    ///< required, finite, |y| <= kMaxPointerCoordinate (metres)
  Corner corner = Corner::bottom;  ///< "bottom" (default) | "top"
  Pointer pointer() const { return {x, y, corner}; }
};

/// End of a drag: the server may forget per-drag state.
struct Release {
  std::optional<std::uint32_t> seq;  ///< optional, integer 0..2^32-1
};

/// Switch model (and optionally other settings) mid-session; the server answers
/// with a new ready. Fields left out keep the session's current value.
struct ModelSwitch {
  std::string model;  ///< required, one of model_names()
  std::optional<Sheet> page;
  std::optional<Grid> grid;
  std::optional<std::string> paper;
  std::optional<Encoding> encoding;
  /// The settings after the switch: @p current with the given fields replaced.
  Hello apply(const Hello& current) const;
};

/// Why a client message was refused: what the server sends back as an error.
struct ProtocolError {
  ErrorCode code = ErrorCode::internal;
  std::string message;               ///< a sentence a client developer can act on
  std::optional<std::uint32_t> seq;  ///< the grab/release's seq when it was readable
};

/// What a client may send, parsed and validated (a ProtocolError for anything
/// refused).
using ClientMessage = std::variant<Hello, Grab, Release, ModelSwitch, ProtocolError>;

/// Parses one text message from a client. Never throws: invalid JSON, a wrong
/// type, a missing required field, a number out of range (NaN/inf cannot occur in
/// JSON; 1e999 or strings in place of numbers are refused), an unknown model or
/// paper, a protocol version other than kProtocolVersion and text longer than
/// kMaxControlMessageBytes all give a ProtocolError with the matching code.
/// Unknown fields are ignored. Model names are checked against model_names()
/// (all eight); whether a model can be served (live or cached) is the server's
/// decision (not_cached). The grid is only checked against kMinGridSide..
/// kMaxGridSide; the server caps it further and says so in ready.
ClientMessage parse_client_message(std::string_view text);

/// The server's limits, sent in ready.
struct Limits {
  Grid max_grid{kMaxGridSide, kMaxGridSide};  ///< largest grid served
  std::size_t max_message_bytes = kMaxControlMessageBytes;
  std::size_t max_sessions = 0;
};

/// A table made for another page than the session's, similar to it (the same
/// aspect ratio and gravity number: cache/store.hpp), that serves it scaled.
struct ScaledFrom {
  Sheet page;         ///< the table's page
  std::string paper;  ///< the table's stock
  double scale = 1;   ///< the session's page width over the table's
};

/// The server's answer to hello and model.
struct Ready {
  int protocol = kProtocolVersion;
  std::string model;
  Sheet page;
  Grid grid;                           ///< after capping to limits.max_grid
  std::optional<Grid> requested_grid;  ///< set (and sent) only when the grid was capped
  std::string paper = "office80";
  Encoding encoding = Encoding::q16;
  Source source = Source::live;
  std::vector<std::string> models;  ///< models this server can serve
  Limits limits;
  /// Set while the turn-cache table of `model` is being computed for these
  /// settings (on demand): the live model whose frames are served meanwhile.
  std::optional<std::string> stand_in;
  /// With stand_in: lattice points of the table done so far, and their total.
  std::optional<std::pair<int, int>> preparing;
  /// Set when the frames come from a similar page's table, scaled.
  std::optional<ScaledFrom> scaled_from;
};

/// While a table is prepared: how far it is (at most about once a second).
struct Progress {
  std::string model;
  int done = 0;
  int total = 0;
};

/// An error as received by a client: the code is kept as text, so that a client
/// built against an older list still reads codes it does not know.
struct ErrorReply {
  std::string code;
  std::string message;
  std::optional<std::uint32_t> seq;
};

/// What a server may send as text, parsed (ProtocolError when it is malformed).
using ServerMessage = std::variant<Ready, ErrorReply, ProtocolError, Progress>;
/// Parses a server's text message (tests, load generator). Never throws.
ServerMessage parse_server_message(std::string_view text);

// Serializers: compact JSON text, numbers written to round-trip exactly.
std::string to_json(const Ready& ready);
std::string to_json(const Progress& progress);    ///< {"type":"progress","model","done","total"}
std::string to_json(const ProtocolError& error);  ///< {"type":"error","code",...}
std::string to_json(const Hello& hello);          ///< every field written
std::string to_json(const Grab& grab);
std::string to_json(const Release& release);
std::string to_json(const ModelSwitch& change);  ///< only the given fields

/// Shorthand for building an error.
inline ProtocolError make_error(ErrorCode code, std::string message,
                                std::optional<std::uint32_t> seq = std::nullopt) {
  return ProtocolError{code, std::move(message), seq};
}

}  // namespace pageturn::protocol
