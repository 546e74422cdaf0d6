#include "protocol/messages.hpp"

#include <charconv>
#include <cmath>
#include <limits>
#include <optional>

#include <array>
#include <cmath>
#include <limits>

#include <nlohmann/json.hpp>

#include "models/core/error.hpp"
#include "models/core/model.hpp"
#include "models/registry.hpp"

namespace pageturn::protocol {
namespace {

using json = nlohmann::json;
using Seq = std::optional<std::uint32_t>;

constexpr std::array kErrorCodes = {
    ErrorCode::bad_json,      ErrorCode::bad_message,
    ErrorCode::unknown_model, ErrorCode::unknown_paper,
    ErrorCode::out_of_range,  ErrorCode::unsupported_protocol,
    ErrorCode::not_cached,    ErrorCode::not_ready,
    ErrorCode::overloaded,    ErrorCode::binary_not_expected,
    ErrorCode::too_large,     ErrorCode::model_failed,
    ErrorCode::internal,      ErrorCode::too_fast,
};

/// A refusal travelling up through the field readers.
struct Refusal {
  ProtocolError error;
};

[[noreturn]] void refuse(ErrorCode code, std::string message, Seq seq = std::nullopt) {
  throw Refusal{ProtocolError{code, std::move(message), seq}};
}

std::string quote_name(std::string_view s) {
  // Only used for short, already validated-as-string values; cut long ones.
  constexpr std::size_t kMax = 40;
  std::string out = "\"";
  out.append(s.substr(0, kMax));
  if (s.size() > kMax) out.append("...");
  out.push_back('"');
  return out;
}

// Field readers. A field absent from the object returns nullptr / false; a field
// of the wrong JSON type refuses with bad_message; a value out of range refuses
// with out_of_range.

const json* find(const json& object, const char* key) {
  auto it = object.find(key);
  return it == object.end() ? nullptr : &*it;
}

double number_value(const json& v, const char* key, Seq seq) {
  if (!v.is_number()) refuse(ErrorCode::bad_message, std::string(key) + " must be a number", seq);
  const double d = v.get<double>();
  if (!std::isfinite(d)) refuse(ErrorCode::out_of_range, std::string(key) + " must be finite", seq);
  return d;
}

std::int64_t integer_value(const json& v, const char* key, std::int64_t lo, std::int64_t hi,
                           Seq seq) {
  if (!v.is_number()) refuse(ErrorCode::bad_message, std::string(key) + " must be an integer", seq);
  if (!v.is_number_integer())
    refuse(ErrorCode::out_of_range, std::string(key) + " must be an integer", seq);
  std::int64_t value = 0;
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))
      refuse(ErrorCode::out_of_range, std::string(key) + " is too large", seq);
    value = static_cast<std::int64_t>(u);
  } else {
    value = v.get<std::int64_t>();
  }
  if (value < lo || value > hi)
    refuse(ErrorCode::out_of_range,
           std::string(key) + " must be in " + std::to_string(lo) + ".." + std::to_string(hi), seq);
  return value;
}

const std::string& string_value(const json& v, const char* key, Seq seq) {
  if (!v.is_string()) refuse(ErrorCode::bad_message, std::string(key) + " must be a string", seq);
  return v.get_ref<const std::string&>();
}

std::uint32_t read_seq(const json& object, bool required) {
  const json* v = find(object, "seq");
  if (!v) {
    if (required) refuse(ErrorCode::bad_message, "seq is required");
    return 0;
  }
  return static_cast<std::uint32_t>(
      integer_value(*v, "seq", 0, std::numeric_limits<std::uint32_t>::max(), std::nullopt));
}

void read_protocol(const json& object) {
  const json* v = find(object, "protocol");
  if (!v) return;
  if (!v->is_number()) refuse(ErrorCode::bad_message, "protocol must be an integer");
  if (!v->is_number_integer() || v->get<double>() != kProtocolVersion)
    refuse(ErrorCode::unsupported_protocol,
           "this server speaks protocol " + std::to_string(kProtocolVersion));
}

std::string read_model(const json& v) {
  const std::string& name = string_value(v, "model", std::nullopt);
  for (std::string_view known : model_names())
    if (known == name) return name;
  std::string list;
  for (std::string_view known : model_names()) {
    if (!list.empty()) list += ", ";
    list += known;
  }
  refuse(ErrorCode::unknown_model, "unknown model " + quote_name(name) + "; models are " + list);
}

Sheet read_page(const json& v) {
  if (!v.is_object())
    refuse(ErrorCode::bad_message, "page must be an object {\"width\":w,\"height\":h}");
  const json* w = find(v, "width");
  const json* h = find(v, "height");
  if (!w || !h) refuse(ErrorCode::bad_message, "page needs width and height (metres)");
  Sheet sheet{number_value(*w, "page.width", std::nullopt),
              number_value(*h, "page.height", std::nullopt)};
  try {
    validate(sheet);
  } catch (const InvalidInput& e) {
    refuse(ErrorCode::out_of_range, e.what());
  }
  return sheet;
}

Grid read_grid(const json& v) {
  if (!v.is_array() || v.size() != 2)
    refuse(ErrorCode::bad_message, "grid must be an array [nx, ny] of two integers");
  Grid grid;
  grid.nx = static_cast<int>(integer_value(v[0], "grid[0]", kMinGridSide, kMaxGridSide, {}));
  grid.ny = static_cast<int>(integer_value(v[1], "grid[1]", kMinGridSide, kMaxGridSide, {}));
  return grid;
}

std::string read_paper(const json& v) {
  const std::string& name = string_value(v, "paper", std::nullopt);
  try {
    return paper_stock(name).name;  // a custom stock's canonical text
  } catch (const InvalidInput& e) {
    refuse(ErrorCode::unknown_paper, e.what());
  }
}

Encoding read_encoding(const json& v) {
  const std::string& name = string_value(v, "encoding", std::nullopt);
  if (auto e = encoding_from_string(name)) return *e;
  refuse(ErrorCode::out_of_range, "encoding must be \"f32\" or \"q16\"");
}

Hello parse_hello(const json& object) {
  read_protocol(object);
  Hello hello;
  if (const json* v = find(object, "model")) hello.model = read_model(*v);
  if (const json* v = find(object, "page")) hello.page = read_page(*v);
  if (const json* v = find(object, "grid")) hello.grid = read_grid(*v);
  if (const json* v = find(object, "paper")) hello.paper = read_paper(*v);
  if (const json* v = find(object, "encoding")) hello.encoding = read_encoding(*v);
  return hello;
}

ModelSwitch parse_model_switch(const json& object) {
  read_protocol(object);
  ModelSwitch change;
  const json* model = find(object, "model");
  if (!model) refuse(ErrorCode::bad_message, "model is required in a \"model\" message");
  change.model = read_model(*model);
  if (const json* v = find(object, "page")) change.page = read_page(*v);
  if (const json* v = find(object, "grid")) change.grid = read_grid(*v);
  if (const json* v = find(object, "paper")) change.paper = read_paper(*v);
  if (const json* v = find(object, "encoding")) change.encoding = read_encoding(*v);
  return change;
}

double read_coordinate(const json& object, const char* key, Seq seq) {
  const json* v = find(object, key);
  if (!v) refuse(ErrorCode::bad_message, std::string(key) + " is required", seq);
  const double d = number_value(*v, key, seq);
  if (std::abs(d) > kMaxPointerCoordinate)
    refuse(ErrorCode::out_of_range, std::string(key) + " must be within ±10 m", seq);
  return d;
}

Grab parse_grab(const json& object) {
  Grab grab;
  grab.seq = read_seq(object, true);
  const Seq seq = grab.seq;
  grab.x = read_coordinate(object, "x", seq);
  grab.y = read_coordinate(object, "y", seq);
  if (const json* v = find(object, "corner")) {
    const std::string& name = string_value(*v, "corner", seq);
    auto corner = corner_from_string(name);
    if (!corner) refuse(ErrorCode::out_of_range, "corner must be \"bottom\" or \"top\"", seq);
    grab.corner = *corner;
  }
  return grab;
}

Release parse_release(const json& object) {
  Release release;
  if (find(object, "seq")) release.seq = read_seq(object, true);
  return release;
}

/// Parses text into an object with a string "type"; refuses otherwise.
json parse_object(std::string_view text, std::string& type) {
  if (text.size() > kMaxControlMessageBytes)
    refuse(ErrorCode::too_large,
           "control messages are limited to " + std::to_string(kMaxControlMessageBytes) + " bytes");
  json object = json::parse(text.begin(), text.end(), nullptr, false);
  if (object.is_discarded())
    refuse(ErrorCode::bad_json,
           "not a JSON document (NaN, Infinity and numbers beyond double range are not JSON)");
  if (!object.is_object()) refuse(ErrorCode::bad_message, "a message must be a JSON object");
  const json* t = find(object, "type");
  if (!t) refuse(ErrorCode::bad_message, "a message needs a \"type\"");
  type = string_value(*t, "type", std::nullopt);
  return object;
}

// --- serialization helpers ---

json grid_json(const Grid& g) { return json::array({g.nx, g.ny}); }
json page_json(const Sheet& s) { return json{{"width", s.width}, {"height", s.height}}; }

Grid grid_from(const json& v) { return read_grid(v); }

}  // namespace

std::string_view to_string(ErrorCode code) {
  switch (code) {
    case ErrorCode::bad_json: return "bad_json";
    case ErrorCode::bad_message: return "bad_message";
    case ErrorCode::unknown_model: return "unknown_model";
    case ErrorCode::unknown_paper: return "unknown_paper";
    case ErrorCode::out_of_range: return "out_of_range";
    case ErrorCode::unsupported_protocol: return "unsupported_protocol";
    case ErrorCode::not_cached: return "not_cached";
    case ErrorCode::not_ready: return "not_ready";
    case ErrorCode::overloaded: return "overloaded";
    case ErrorCode::binary_not_expected: return "binary_not_expected";
    case ErrorCode::too_large: return "too_large";
    case ErrorCode::model_failed: return "model_failed";
    case ErrorCode::internal: return "internal";
    case ErrorCode::too_fast: return "too_fast";
  }
  return "internal";
}

std::optional<ErrorCode> error_code_from_string(std::string_view name) {
  for (ErrorCode code : kErrorCodes)
    if (to_string(code) == name) return code;
  return std::nullopt;
}

std::span<const ErrorCode> all_error_codes() { return kErrorCodes; }

std::string_view to_string(Encoding encoding) { return encoding == Encoding::q16 ? "q16" : "f32"; }
std::optional<Encoding> encoding_from_string(std::string_view name) {
  if (name == "f32") return Encoding::f32;
  if (name == "q16") return Encoding::q16;
  return std::nullopt;
}

std::string_view to_string(Corner corner) { return corner == Corner::top ? "top" : "bottom"; }
std::optional<Corner> corner_from_string(std::string_view name) {
  if (name == "bottom") return Corner::bottom;
  if (name == "top") return Corner::top;
  return std::nullopt;
}

std::string_view to_string(Source source) { return source == Source::cache ? "cache" : "live"; }
std::optional<Source> source_from_string(std::string_view name) {
  if (name == "live") return Source::live;
  if (name == "cache") return Source::cache;
  return std::nullopt;
}

Hello ModelSwitch::apply(const Hello& current) const {
  Hello next = current;
  next.model = model;
  if (page) next.page = *page;
  if (grid) next.grid = *grid;
  if (paper) next.paper = *paper;
  if (encoding) next.encoding = *encoding;
  return next;
}

namespace {

/// The grab as every client writes it, with no white space:
///   {"type":"grab","seq":N,"x":X,"y":Y} or ...,"y":Y,"corner":"bottom"|"top"}
/// parsed without building a JSON tree (the server reads one per pointer move).
/// It accepts only what the full parser accepts the same way -- JSON numbers by the
/// JSON grammar, seq a u32, |x|, |y| ≤ 10 m -- and says nullopt for anything else,
/// which then takes the full path with its error messages.
class GrabFastPath {
 public:
  explicit GrabFastPath(std::string_view t) : t_(t) {}

  std::optional<Grab> parse() {
    Grab g;
    double seq = 0;
    if (!lit(R"({"type":"grab","seq":)") || !number(seq, true) || !lit(R"(,"x":)") ||
        !number(g.x, false) || !lit(R"(,"y":)") || !number(g.y, false))
      return std::nullopt;
    if (lit(R"(,"corner":"bottom")")) {
      g.corner = Corner::bottom;
    } else if (lit(R"(,"corner":"top")")) {
      g.corner = Corner::top;
    }
    if (!lit("}") || p_ != t_.size()) return std::nullopt;
    if (seq > static_cast<double>(std::numeric_limits<std::uint32_t>::max())) return std::nullopt;
    if (!(std::abs(g.x) <= kMaxPointerCoordinate) || !(std::abs(g.y) <= kMaxPointerCoordinate))
      return std::nullopt;
    g.seq = static_cast<std::uint32_t>(seq);
    return g;
  }

 private:
  bool lit(std::string_view s) {
    if (t_.substr(p_, s.size()) != s) return false;
    p_ += s.size();
    return true;
  }
  bool digit() const { return p_ < t_.size() && t_[p_] >= '0' && t_[p_] <= '9'; }
  /// A JSON number (-?(0|[1-9]d*)(.d+)?([eE][+-]?d+)?), or for an integer only
  /// the unsigned part, converted exactly as strtod would.
  bool number(double& out, bool unsigned_integer) {
    const std::size_t start = p_;
    if (!unsigned_integer && p_ < t_.size() && t_[p_] == '-') ++p_;
    if (!digit()) return false;
    if (t_[p_] == '0') {
      ++p_;
    } else {
      while (digit()) ++p_;
    }
    if (unsigned_integer) {
      if (p_ - start > 10) return false;
    } else {
      if (p_ < t_.size() && t_[p_] == '.') {
        ++p_;
        if (!digit()) return false;
        while (digit()) ++p_;
      }
      if (p_ < t_.size() && (t_[p_] == 'e' || t_[p_] == 'E')) {
        ++p_;
        if (p_ < t_.size() && (t_[p_] == '+' || t_[p_] == '-')) ++p_;
        if (!digit()) return false;
        while (digit()) ++p_;
      }
    }
    const auto [end, ec] = std::from_chars(t_.data() + start, t_.data() + p_, out);
    return ec == std::errc() && end == t_.data() + p_ && std::isfinite(out);
  }

  std::string_view t_;
  std::size_t p_ = 0;
};

}  // namespace

ClientMessage parse_client_message(std::string_view text) {
  // The size limit first: a canonical grab padded with whitespace is as large
  // as any other message (the fast path would read it all the same).
  if (text.size() <= kMaxControlMessageBytes)
    if (auto grab = GrabFastPath(text).parse()) return *grab;
  try {
    std::string type;
    const json object = parse_object(text, type);
    if (type == "hello") return parse_hello(object);
    if (type == "grab") return parse_grab(object);
    if (type == "release") return parse_release(object);
    if (type == "model") return parse_model_switch(object);
    return make_error(ErrorCode::bad_message, "unknown message type " + quote_name(type) +
                                                  "; clients send hello, grab, release or model");
  } catch (const Refusal& r) {
    return r.error;
  } catch (const std::exception& e) {
    // nlohmann type errors cannot occur after the checks above; allocation can.
    return make_error(ErrorCode::internal, std::string("cannot parse message: ") + e.what());
  }
}

ServerMessage parse_server_message(std::string_view text) {
  try {
    std::string type;
    const json object = parse_object(text, type);
    if (type == "error") {
      ErrorReply reply;
      const json* code = find(object, "code");
      if (!code) refuse(ErrorCode::bad_message, "error needs a code");
      reply.code = string_value(*code, "code", std::nullopt);
      if (const json* m = find(object, "message")) reply.message = string_value(*m, "message", {});
      if (find(object, "seq")) reply.seq = read_seq(object, true);
      return reply;
    }
    if (type == "ready") {
      Ready ready;
      read_protocol(object);
      const json* model = find(object, "model");
      if (!model) refuse(ErrorCode::bad_message, "ready needs a model");
      ready.model = string_value(*model, "model", std::nullopt);
      if (const json* v = find(object, "page")) ready.page = read_page(*v);
      const json* grid = find(object, "grid");
      if (!grid) refuse(ErrorCode::bad_message, "ready needs a grid");
      ready.grid = grid_from(*grid);
      if (const json* v = find(object, "requested_grid")) ready.requested_grid = grid_from(*v);
      if (const json* v = find(object, "paper")) ready.paper = string_value(*v, "paper", {});
      if (const json* v = find(object, "encoding")) ready.encoding = read_encoding(*v);
      if (const json* v = find(object, "source")) {
        auto s = source_from_string(string_value(*v, "source", {}));
        if (!s) refuse(ErrorCode::out_of_range, "source must be \"live\" or \"cache\"");
        ready.source = *s;
      }
      if (const json* v = find(object, "models")) {
        if (!v->is_array()) refuse(ErrorCode::bad_message, "models must be an array");
        for (const json& m : *v) ready.models.push_back(string_value(m, "models[]", {}));
      }
      if (const json* v = find(object, "limits")) {
        if (!v->is_object()) refuse(ErrorCode::bad_message, "limits must be an object");
        if (const json* g = find(*v, "max_grid")) ready.limits.max_grid = grid_from(*g);
        constexpr std::int64_t kBig = std::numeric_limits<std::int32_t>::max();
        if (const json* m = find(*v, "max_message_bytes"))
          ready.limits.max_message_bytes =
              static_cast<std::size_t>(integer_value(*m, "max_message_bytes", 0, kBig, {}));
        if (const json* m = find(*v, "max_sessions"))
          ready.limits.max_sessions =
              static_cast<std::size_t>(integer_value(*m, "max_sessions", 0, kBig, {}));
      }
      if (const json* v = find(object, "stand_in"))
        ready.stand_in = string_value(*v, "stand_in", {});
      if (const json* v = find(object, "preparing")) {
        if (!v->is_object()) refuse(ErrorCode::bad_message, "preparing must be an object");
        constexpr std::int64_t kBig = std::numeric_limits<std::int32_t>::max();
        const json* done = find(*v, "done");
        const json* total = find(*v, "total");
        if (!done || !total) refuse(ErrorCode::bad_message, "preparing needs done and total");
        ready.preparing = std::pair{static_cast<int>(integer_value(*done, "done", 0, kBig, {})),
                                    static_cast<int>(integer_value(*total, "total", 0, kBig, {}))};
      }
      if (const json* v = find(object, "scaled_from")) {
        if (!v->is_object()) refuse(ErrorCode::bad_message, "scaled_from must be an object");
        const json* page = find(*v, "page");
        const json* paper = find(*v, "paper");
        const json* scale = find(*v, "scale");
        if (!page || !paper || !scale || !scale->is_number())
          refuse(ErrorCode::bad_message, "scaled_from needs page, paper and a number scale");
        ScaledFrom from;
        from.page = read_page(*page);
        from.paper = string_value(*paper, "paper", {});
        from.scale = scale->get<double>();
        if (!std::isfinite(from.scale) || from.scale <= 0)
          refuse(ErrorCode::out_of_range, "scaled_from.scale must be > 0");
        ready.scaled_from = from;
      }
      return ready;
    }
    if (type == "progress") {
      Progress p;
      constexpr std::int64_t kBig = std::numeric_limits<std::int32_t>::max();
      const json* model = find(object, "model");
      const json* done = find(object, "done");
      const json* total = find(object, "total");
      if (!model || !done || !total)
        refuse(ErrorCode::bad_message, "progress needs model, done and total");
      p.model = string_value(*model, "model", std::nullopt);
      p.done = static_cast<int>(integer_value(*done, "done", 0, kBig, {}));
      p.total = static_cast<int>(integer_value(*total, "total", 0, kBig, {}));
      return p;
    }
    return make_error(ErrorCode::bad_message, "unknown server message type " + quote_name(type));
  } catch (const Refusal& r) {
    return r.error;
  } catch (const std::exception& e) {
    return make_error(ErrorCode::internal, std::string("cannot parse message: ") + e.what());
  }
}

std::string to_json(const Ready& ready) {
  json models = json::array();
  for (const std::string& m : ready.models) models.push_back(m);
  json j{{"type", "ready"},
         {"protocol", ready.protocol},
         {"model", ready.model},
         {"page", page_json(ready.page)},
         {"grid", grid_json(ready.grid)},
         {"paper", ready.paper},
         {"encoding", to_string(ready.encoding)},
         {"source", to_string(ready.source)},
         {"models", std::move(models)},
         {"limits",
          {{"max_grid", grid_json(ready.limits.max_grid)},
           {"max_message_bytes", ready.limits.max_message_bytes},
           {"max_sessions", ready.limits.max_sessions}}}};
  if (ready.requested_grid) j["requested_grid"] = grid_json(*ready.requested_grid);
  if (ready.stand_in) j["stand_in"] = *ready.stand_in;
  if (ready.preparing)
    j["preparing"] = {{"done", ready.preparing->first}, {"total", ready.preparing->second}};
  if (ready.scaled_from)
    j["scaled_from"] = {{"page", page_json(ready.scaled_from->page)},
                        {"paper", ready.scaled_from->paper},
                        {"scale", ready.scaled_from->scale}};
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string to_json(const Progress& progress) {
  const json j{{"type", "progress"},
               {"model", progress.model},
               {"done", progress.done},
               {"total", progress.total}};
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string to_json(const ProtocolError& error) {
  json j{{"type", "error"}, {"code", to_string(error.code)}, {"message", error.message}};
  if (error.seq) j["seq"] = *error.seq;
  // replace: a message quoting invalid UTF-8 from a client must not throw.
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string to_json(const Hello& hello) {
  json j{{"type", "hello"},
         {"protocol", hello.protocol},
         {"model", hello.model},
         {"page", page_json(hello.page)},
         {"grid", grid_json(hello.grid)},
         {"paper", hello.paper},
         {"encoding", to_string(hello.encoding)}};
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string to_json(const Grab& grab) {
  json j{{"type", "grab"},
         {"seq", grab.seq},
         {"x", grab.x},
         {"y", grab.y},
         {"corner", to_string(grab.corner)}};
  return j.dump();
}

std::string to_json(const Release& release) {
  json j{{"type", "release"}};
  if (release.seq) j["seq"] = *release.seq;
  return j.dump();
}

std::string to_json(const ModelSwitch& change) {
  json j{{"type", "model"}, {"model", change.model}};
  if (change.page) j["page"] = page_json(*change.page);
  if (change.grid) j["grid"] = grid_json(*change.grid);
  if (change.paper) j["paper"] = *change.paper;
  if (change.encoding) j["encoding"] = to_string(*change.encoding);
  return j.dump(-1, ' ', false, json::error_handler_t::replace);
}

}  // namespace pageturn::protocol
