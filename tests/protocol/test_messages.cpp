// Control messages: defaults, round trips of every message, the table of
// malformed inputs with their error codes (protocol/PROTOCOL.md).

#include "protocol/messages.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <set>
#include <string>
#include <variant>

#include "models/core/model.hpp"
#include "models/registry.hpp"

namespace pageturn::protocol {
namespace {

template <class T>
T expect_as(const ClientMessage& m, const std::string& text) {
  if (const auto* e = std::get_if<ProtocolError>(&m))
    ADD_FAILURE() << text << " refused: " << to_string(e->code) << ": " << e->message;
  EXPECT_TRUE(std::holds_alternative<T>(m)) << text;
  return std::holds_alternative<T>(m) ? std::get<T>(m) : T{};
}

bool same(const Hello& a, const Hello& b) {
  return a.protocol == b.protocol && a.model == b.model && a.page.width == b.page.width &&
         a.page.height == b.page.height && a.grid.nx == b.grid.nx && a.grid.ny == b.grid.ny &&
         a.paper == b.paper && a.encoding == b.encoding;
}

TEST(Messages, HelloDefaultsWhenOnlyTypeIsGiven) {
  const std::string text = R"({"type":"hello"})";
  const Hello h = expect_as<Hello>(parse_client_message(text), text);
  EXPECT_EQ(h.protocol, 1);
  EXPECT_EQ(h.model, "cone");
  EXPECT_EQ(h.page.width, 0.15);
  EXPECT_EQ(h.page.height, 0.22);
  EXPECT_EQ(h.grid.nx, 16);
  EXPECT_EQ(h.grid.ny, 24);
  EXPECT_EQ(h.paper, "office80");
  EXPECT_EQ(h.encoding, Encoding::q16);
}

TEST(Messages, HelloOfDesignMdParses) {
  const std::string text =
      R"({"type":"hello","protocol":1,"model":"cone","page":{"width":0.15,"height":0.22},)"
      R"("grid":[16,24],"paper":"office80","encoding":"q16"})";
  EXPECT_TRUE(same(expect_as<Hello>(parse_client_message(text), text), Hello{}));
}

TEST(Messages, AHelloMayNameACustomPaperAndGetsItsCanonicalName) {
  const std::string text = R"({"type":"hello","paper":"E=2.5,grammage=80,thickness=120"})";
  const Hello h = expect_as<Hello>(parse_client_message(text), text);
  EXPECT_EQ(h.paper, "grammage=80,thickness=120,E=2.5,nu=0.33");
  const std::string preset = R"({"type":"hello","paper":"newsprint45"})";
  EXPECT_EQ(expect_as<Hello>(parse_client_message(preset), preset).paper, "newsprint45");
}

TEST(Messages, HelloRoundTripsEveryField) {
  Hello h;
  h.model = "peel2d";
  h.page = {0.1234567890123, 0.3};
  h.grid = {2, 256};
  h.paper = "survey";
  h.encoding = Encoding::f32;
  const std::string text = to_json(h);
  EXPECT_TRUE(same(expect_as<Hello>(parse_client_message(text), text), h)) << text;
}

TEST(Messages, EveryModelNameIsAcceptedInHello) {
  for (std::string_view name : model_names()) {
    Hello h;
    h.model = std::string(name);
    const std::string text = to_json(h);
    EXPECT_EQ(expect_as<Hello>(parse_client_message(text), text).model, name);
  }
}

TEST(Messages, GrabRoundTrips) {
  for (Corner corner : {Corner::bottom, Corner::top}) {
    const Grab g{4294967295u, -0.123456789012345, 9.999, corner};
    const std::string text = to_json(g);
    const Grab back = expect_as<Grab>(parse_client_message(text), text);
    EXPECT_EQ(back.seq, g.seq);
    EXPECT_EQ(back.x, g.x);  // doubles are written to round-trip exactly
    EXPECT_EQ(back.y, g.y);
    EXPECT_EQ(back.corner, corner);
    EXPECT_EQ(back.pointer().corner, corner);
  }
}

TEST(Messages, GrabCornerDefaultsToBottom) {
  const std::string text = R"({"type":"grab","seq":17,"x":0.11,"y":0.02})";
  const Grab g = expect_as<Grab>(parse_client_message(text), text);
  EXPECT_EQ(g.seq, 17u);
  EXPECT_EQ(g.x, 0.11);
  EXPECT_EQ(g.y, 0.02);
  EXPECT_EQ(g.corner, Corner::bottom);
}

TEST(Messages, ReleaseRoundTripsWithAndWithoutSeq) {
  for (std::optional<std::uint32_t> seq :
       {std::optional<std::uint32_t>{}, std::optional<std::uint32_t>{18u}}) {
    const std::string text = to_json(Release{seq});
    EXPECT_EQ(expect_as<Release>(parse_client_message(text), text).seq, seq) << text;
  }
}

TEST(Messages, ModelSwitchRoundTripsAndAppliesOnlyGivenFields) {
  ModelSwitch only_model;
  only_model.model = "cylinder";
  std::string text = to_json(only_model);
  ModelSwitch back = expect_as<ModelSwitch>(parse_client_message(text), text);
  EXPECT_EQ(back.model, "cylinder");
  EXPECT_FALSE(back.page || back.grid || back.paper || back.encoding);

  Hello current;
  current.grid = {30, 40};
  current.encoding = Encoding::f32;
  const Hello next = back.apply(current);
  EXPECT_EQ(next.model, "cylinder");
  EXPECT_EQ(next.grid.nx, 30);
  EXPECT_EQ(next.encoding, Encoding::f32);

  ModelSwitch full{"peel3d", Sheet{0.2, 0.3}, Grid{8, 9}, std::string("survey"), Encoding::q16};
  text = to_json(full);
  back = expect_as<ModelSwitch>(parse_client_message(text), text);
  const Hello applied = back.apply(current);
  Hello expected{1, "peel3d", {0.2, 0.3}, {8, 9}, "survey", Encoding::q16};
  EXPECT_TRUE(same(applied, expected)) << text;
}

TEST(Messages, UnknownFieldsAreIgnored) {
  const std::string text =
      R"({"type":"grab","seq":1,"x":0.1,"y":0.0,"pressure":0.5,"extra":{"a":[1,2,null]}})";
  EXPECT_EQ(expect_as<Grab>(parse_client_message(text), text).seq, 1u);
}

TEST(Messages, ReadyRoundTrips) {
  Ready r;
  r.model = "cylinder";
  r.page = {0.15, 0.22};
  r.grid = {64, 64};
  r.requested_grid = Grid{100, 100};
  r.paper = "office80";
  r.encoding = Encoding::f32;
  r.source = Source::cache;
  r.models = {"peel2d", "peel3d", "cylinder", "cone"};
  r.limits = {Grid{64, 64}, 4096, 1000};
  const std::string text = to_json(r);
  const ServerMessage m = parse_server_message(text);
  ASSERT_TRUE(std::holds_alternative<Ready>(m)) << text;
  const Ready& b = std::get<Ready>(m);
  EXPECT_EQ(b.protocol, 1);
  EXPECT_EQ(b.model, r.model);
  EXPECT_EQ(b.page.width, r.page.width);
  EXPECT_EQ(b.page.height, r.page.height);
  EXPECT_EQ(b.grid.nx, 64);
  ASSERT_TRUE(b.requested_grid);
  EXPECT_EQ(b.requested_grid->ny, 100);
  EXPECT_EQ(b.paper, r.paper);
  EXPECT_EQ(b.encoding, r.encoding);
  EXPECT_EQ(b.source, r.source);
  EXPECT_EQ(b.models, r.models);
  EXPECT_EQ(b.limits.max_grid.nx, 64);
  EXPECT_EQ(b.limits.max_message_bytes, 4096u);
  EXPECT_EQ(b.limits.max_sessions, 1000u);
  EXPECT_FALSE(b.scaled_from);

  r.scaled_from = ScaledFrom{{0.15, 0.22}, "office80", 1.0314};
  const Ready scaled = std::get<Ready>(parse_server_message(to_json(r)));
  ASSERT_TRUE(scaled.scaled_from);
  EXPECT_EQ(scaled.scaled_from->page.height, 0.22);
  EXPECT_EQ(scaled.scaled_from->paper, "office80");
  EXPECT_EQ(scaled.scaled_from->scale, 1.0314);
  r.scaled_from.reset();

  r.requested_grid.reset();
  EXPECT_EQ(to_json(r).find("requested_grid"), std::string::npos);
}

TEST(Messages, ErrorRoundTripsForEveryCode) {
  for (ErrorCode code : all_error_codes()) {
    for (std::optional<std::uint32_t> seq :
         {std::optional<std::uint32_t>{}, std::optional<std::uint32_t>{7u}}) {
      const std::string text = to_json(make_error(code, "why \"quoted\" \u00e9", seq));
      const ServerMessage m = parse_server_message(text);
      ASSERT_TRUE(std::holds_alternative<ErrorReply>(m)) << text;
      const ErrorReply& e = std::get<ErrorReply>(m);
      EXPECT_EQ(e.code, to_string(code));
      EXPECT_EQ(e.message, "why \"quoted\" \u00e9");
      EXPECT_EQ(e.seq, seq);
    }
  }
}

TEST(Messages, ErrorWithInvalidUtf8MessageStillSerializes) {
  const std::string text = to_json(make_error(ErrorCode::bad_message, "bad \xff\xfe byte"));
  EXPECT_TRUE(std::holds_alternative<ErrorReply>(parse_server_message(text))) << text;
}

TEST(Messages, ErrorCodeNamesAreStableAndUnique) {
  // The names are part of the protocol: this list must only grow.
  const std::vector<std::string> expected = {"bad_json",      "bad_message",
                                             "unknown_model", "unknown_paper",
                                             "out_of_range",  "unsupported_protocol",
                                             "not_cached",    "not_ready",
                                             "overloaded",    "binary_not_expected",
                                             "too_large",     "model_failed",
                                             "internal",      "too_fast"};
  std::vector<std::string> names;
  for (ErrorCode c : all_error_codes()) {
    names.emplace_back(to_string(c));
    EXPECT_EQ(error_code_from_string(to_string(c)), c);
  }
  EXPECT_EQ(names, expected);
  EXPECT_EQ(std::set<std::string>(names.begin(), names.end()).size(), names.size());
  EXPECT_FALSE(error_code_from_string("nope"));
}

TEST(Messages, EnumNamesRoundTrip) {
  for (Encoding e : {Encoding::f32, Encoding::q16})
    EXPECT_EQ(encoding_from_string(to_string(e)), e);
  for (Corner c : {Corner::bottom, Corner::top}) EXPECT_EQ(corner_from_string(to_string(c)), c);
  for (Source s : {Source::live, Source::cache}) EXPECT_EQ(source_from_string(to_string(s)), s);
  EXPECT_FALSE(encoding_from_string("Q16"));
  EXPECT_FALSE(corner_from_string(""));
}

struct Malformed {
  const char* what;
  std::string text;
  ErrorCode code;
  std::optional<std::uint32_t> seq = std::nullopt;
};

std::vector<Malformed> malformed_table() {
  std::vector<Malformed> t = {
      // Not JSON at all, or not an object.
      {"empty", "", ErrorCode::bad_json},
      {"garbage", "hello", ErrorCode::bad_json},
      {"truncated", R"({"type":"grab","seq":1,"x":0.1)", ErrorCode::bad_json},
      {"trailing garbage", R"({"type":"hello"} x)", ErrorCode::bad_json},
      {"NaN literal", R"({"type":"grab","seq":1,"x":NaN,"y":0})", ErrorCode::bad_json},
      {"Infinity literal", R"({"type":"grab","seq":1,"x":Infinity,"y":0})", ErrorCode::bad_json},
      {"-Infinity literal", R"({"type":"grab","seq":1,"x":-Infinity,"y":0})", ErrorCode::bad_json},
      {"1e999 overflows double", R"({"type":"grab","seq":1,"x":1e999,"y":0})", ErrorCode::bad_json},
      {"-1e999 overflows double", R"({"type":"grab","seq":1,"x":-1e999,"y":0})",
       ErrorCode::bad_json},
      {"invalid UTF-8", "{\"type\":\"hello\",\"model\":\"\xff\"}", ErrorCode::bad_json},
      {"single quotes", "{'type':'hello'}", ErrorCode::bad_json},
      {"array", R"([{"type":"hello"}])", ErrorCode::bad_message},
      {"string", R"("hello")", ErrorCode::bad_message},
      {"number", "17", ErrorCode::bad_message},
      {"null", "null", ErrorCode::bad_message},
      // Type.
      {"no type", R"({"seq":1,"x":0.1,"y":0})", ErrorCode::bad_message},
      {"type not a string", R"({"type":3})", ErrorCode::bad_message},
      {"unknown type", R"({"type":"frobnicate"})", ErrorCode::bad_message},
      {"server type from client", R"({"type":"ready"})", ErrorCode::bad_message},
      {"type case", R"({"type":"Hello"})", ErrorCode::bad_message},
      // Grab: missing fields, wrong types, ranges.
      {"grab without seq", R"({"type":"grab","x":0.1,"y":0})", ErrorCode::bad_message},
      {"grab without x", R"({"type":"grab","seq":5,"y":0})", ErrorCode::bad_message, 5u},
      {"grab without y", R"({"type":"grab","seq":5,"x":0})", ErrorCode::bad_message, 5u},
      {"x as string", R"({"type":"grab","seq":5,"x":"0.1","y":0})", ErrorCode::bad_message, 5u},
      {"x NaN as string", R"({"type":"grab","seq":5,"x":"NaN","y":0})", ErrorCode::bad_message, 5u},
      {"y inf as string", R"({"type":"grab","seq":5,"x":0,"y":"inf"})", ErrorCode::bad_message, 5u},
      {"x null", R"({"type":"grab","seq":5,"x":null,"y":0})", ErrorCode::bad_message, 5u},
      {"x bool", R"({"type":"grab","seq":5,"x":true,"y":0})", ErrorCode::bad_message, 5u},
      {"x array", R"({"type":"grab","seq":5,"x":[0.1],"y":0})", ErrorCode::bad_message, 5u},
      {"x huge", R"({"type":"grab","seq":5,"x":1e300,"y":0})", ErrorCode::out_of_range, 5u},
      {"y huge negative", R"({"type":"grab","seq":5,"x":0,"y":-1e308})", ErrorCode::out_of_range,
       5u},
      {"x just past 10 m", R"({"type":"grab","seq":5,"x":10.000001,"y":0})",
       ErrorCode::out_of_range, 5u},
      {"x huge integer", R"({"type":"grab","seq":5,"x":123456789012345678901234567890,"y":0})",
       ErrorCode::out_of_range, 5u},
      {"seq as string", R"({"type":"grab","seq":"5","x":0,"y":0})", ErrorCode::bad_message},
      {"seq negative", R"({"type":"grab","seq":-1,"x":0,"y":0})", ErrorCode::out_of_range},
      {"seq 2^32", R"({"type":"grab","seq":4294967296,"x":0,"y":0})", ErrorCode::out_of_range},
      {"seq 2^64-1", R"({"type":"grab","seq":18446744073709551615,"x":0,"y":0})",
       ErrorCode::out_of_range},
      {"seq 1e30", R"({"type":"grab","seq":1e30,"x":0,"y":0})", ErrorCode::out_of_range},
      {"seq fractional", R"({"type":"grab","seq":1.5,"x":0,"y":0})", ErrorCode::out_of_range},
      {"corner unknown", R"({"type":"grab","seq":5,"x":0,"y":0,"corner":"left"})",
       ErrorCode::out_of_range, 5u},
      {"corner number", R"({"type":"grab","seq":5,"x":0,"y":0,"corner":1})", ErrorCode::bad_message,
       5u},
      // Release.
      {"release seq string", R"({"type":"release","seq":"x"})", ErrorCode::bad_message},
      {"release seq negative", R"({"type":"release","seq":-3})", ErrorCode::out_of_range},
      // Hello.
      {"protocol 2", R"({"type":"hello","protocol":2})", ErrorCode::unsupported_protocol},
      {"protocol 0", R"({"type":"hello","protocol":0})", ErrorCode::unsupported_protocol},
      {"protocol 1.5", R"({"type":"hello","protocol":1.5})", ErrorCode::unsupported_protocol},
      {"protocol string", R"({"type":"hello","protocol":"1"})", ErrorCode::bad_message},
      {"unknown model", R"({"type":"hello","model":"origami"})", ErrorCode::unknown_model},
      {"model case", R"({"type":"hello","model":"Cone"})", ErrorCode::unknown_model},
      {"model number", R"({"type":"hello","model":3})", ErrorCode::bad_message},
      {"unknown paper", R"({"type":"hello","paper":"vellum"})", ErrorCode::unknown_paper},
      {"paper object", R"({"type":"hello","paper":{"E":1}})", ErrorCode::bad_message},
      {"custom paper without E", R"({"type":"hello","paper":"grammage=80,thickness=100"})",
       ErrorCode::unknown_paper},
      {"custom paper in metres", R"({"type":"hello","paper":"grammage=80,thickness=1e-4,E=3"})",
       ErrorCode::unknown_paper},
      {"encoding unknown", R"({"type":"hello","encoding":"f64"})", ErrorCode::out_of_range},
      {"encoding number", R"({"type":"hello","encoding":1})", ErrorCode::bad_message},
      {"grid too small", R"({"type":"hello","grid":[1,24]})", ErrorCode::out_of_range},
      {"grid too large", R"({"type":"hello","grid":[16,257]})", ErrorCode::out_of_range},
      {"grid huge", R"({"type":"hello","grid":[16,1e300]})", ErrorCode::out_of_range},
      {"grid negative", R"({"type":"hello","grid":[-16,24]})", ErrorCode::out_of_range},
      {"grid fractional", R"({"type":"hello","grid":[16.5,24]})", ErrorCode::out_of_range},
      {"grid one element", R"({"type":"hello","grid":[16]})", ErrorCode::bad_message},
      {"grid three elements", R"({"type":"hello","grid":[16,24,2]})", ErrorCode::bad_message},
      {"grid as string", R"({"type":"hello","grid":"16x24"})", ErrorCode::bad_message},
      {"grid of strings", R"({"type":"hello","grid":["16","24"]})", ErrorCode::bad_message},
      {"page not object", R"({"type":"hello","page":[0.15,0.22]})", ErrorCode::bad_message},
      {"page missing height", R"({"type":"hello","page":{"width":0.15}})", ErrorCode::bad_message},
      {"page width string", R"({"type":"hello","page":{"width":"0.15","height":0.22}})",
       ErrorCode::bad_message},
      {"page zero", R"({"type":"hello","page":{"width":0,"height":0.22}})",
       ErrorCode::out_of_range},
      {"page negative", R"({"type":"hello","page":{"width":0.15,"height":-0.22}})",
       ErrorCode::out_of_range},
      {"page huge", R"({"type":"hello","page":{"width":1e300,"height":0.22}})",
       ErrorCode::out_of_range},
      {"page 3 m", R"({"type":"hello","page":{"width":3,"height":0.22}})", ErrorCode::out_of_range},
      // Model switch.
      {"model switch without model", R"({"type":"model","grid":[8,8]})", ErrorCode::bad_message},
      {"model switch unknown model", R"({"type":"model","model":"x"})", ErrorCode::unknown_model},
      {"model switch bad grid", R"({"type":"model","model":"cone","grid":[0,0]})",
       ErrorCode::out_of_range},
      {"model switch protocol 9", R"({"type":"model","model":"cone","protocol":9})",
       ErrorCode::unsupported_protocol},
      // Size.
      {"one byte over the cap",
       R"({"type":"hello","pad":")" + std::string(kMaxControlMessageBytes - 24, 'a') + R"("})",
       ErrorCode::too_large},
      {"a megabyte", std::string(1 << 20, '['), ErrorCode::too_large},
      {"deep nesting under the cap",
       std::string(kMaxControlMessageBytes / 2, '[') +
           std::string(kMaxControlMessageBytes / 2, ']'),
       ErrorCode::bad_message},
  };
  return t;
}

TEST(Messages, EveryMalformedInputGetsItsErrorCode) {
  for (const Malformed& m : malformed_table()) {
    SCOPED_TRACE(m.what);
    const ClientMessage parsed = parse_client_message(m.text);
    ASSERT_TRUE(std::holds_alternative<ProtocolError>(parsed)) << m.text.substr(0, 200);
    const ProtocolError& e = std::get<ProtocolError>(parsed);
    EXPECT_EQ(to_string(e.code), to_string(m.code)) << e.message;
    EXPECT_EQ(e.seq, m.seq);
    EXPECT_FALSE(e.message.empty());
    // The reply the server would send is valid JSON of type error with this code.
    const ServerMessage reply = parse_server_message(to_json(e));
    ASSERT_TRUE(std::holds_alternative<ErrorReply>(reply));
    EXPECT_EQ(std::get<ErrorReply>(reply).code, to_string(m.code));
  }
}

TEST(Messages, SizeCapIsExact) {
  const std::string head = R"({"type":"hello","pad":")";
  const std::string tail = R"("})";
  std::string at_cap =
      head + std::string(kMaxControlMessageBytes - head.size() - tail.size(), 'a') + tail;
  ASSERT_EQ(at_cap.size(), kMaxControlMessageBytes);
  EXPECT_TRUE(std::holds_alternative<Hello>(parse_client_message(at_cap)));
  at_cap.insert(head.size(), "a");
  const ClientMessage over = parse_client_message(at_cap);
  ASSERT_TRUE(std::holds_alternative<ProtocolError>(over));
  EXPECT_EQ(std::get<ProtocolError>(over).code, ErrorCode::too_large);
}

TEST(Messages, BoundaryValuesAreAccepted) {
  for (const char* text : {
           R"({"type":"grab","seq":0,"x":10,"y":-10})",
           R"({"type":"grab","seq":4294967295,"x":-10.0,"y":1e-300})",
           R"({"type":"hello","grid":[2,2]})", R"({"type":"hello","grid":[256,256]})",
           R"({"type":"hello","grid":[16.0,24]})",  // reads as a float, which is not an integer
       }) {
    const ClientMessage m = parse_client_message(text);
    const bool fractional_form = std::string(text).find("16.0") != std::string::npos;
    EXPECT_EQ(std::holds_alternative<ProtocolError>(m), fractional_form) << text;
  }
}

TEST(Messages, AStandInReadyAndProgressRoundTrip) {
  Ready r;
  r.model = "spring-dihedral";
  r.page = {0.1547, 0.22};
  r.grid = {20, 30};
  r.stand_in = "peel3d";
  r.preparing = std::pair{12, 144};
  const std::string text = to_json(r);
  EXPECT_NE(text.find(R"("stand_in":"peel3d")"), std::string::npos) << text;
  const ServerMessage m = parse_server_message(text);
  ASSERT_TRUE(std::holds_alternative<Ready>(m)) << text;
  const Ready& b = std::get<Ready>(m);
  ASSERT_TRUE(b.stand_in);
  EXPECT_EQ(*b.stand_in, "peel3d");
  ASSERT_TRUE(b.preparing);
  EXPECT_EQ(b.preparing->first, 12);
  EXPECT_EQ(b.preparing->second, 144);
  // A ready from a table says neither.
  r.stand_in.reset();
  r.preparing.reset();
  const std::string plain = to_json(r);
  EXPECT_EQ(plain.find("stand_in"), std::string::npos);
  EXPECT_EQ(plain.find("preparing"), std::string::npos);
  EXPECT_FALSE(std::get<Ready>(parse_server_message(plain)).stand_in);

  const std::string p = to_json(Progress{"spring-dihedral", 40, 144});
  EXPECT_EQ(p, R"({"done":40,"model":"spring-dihedral","total":144,"type":"progress"})");
  const ServerMessage q = parse_server_message(p);
  ASSERT_TRUE(std::holds_alternative<Progress>(q));
  EXPECT_EQ(std::get<Progress>(q).done, 40);
  for (const char* bad : {R"({"type":"progress","model":"x","done":1})",
                          R"({"type":"progress","model":"x","done":-1,"total":3})",
                          R"({"type":"ready","model":"x","grid":[4,4],"preparing":{"done":1}})"})
    EXPECT_TRUE(std::holds_alternative<ProtocolError>(parse_server_message(bad))) << bad;
}

TEST(Messages, ServerMessageParserRefusesMalformedText) {
  for (const char* text : {"", "{", R"({"type":"ready"})", R"({"type":"error"})",
                           R"({"type":"ready","model":"cone","grid":[1,1]})", R"({"type":"x"})"}) {
    EXPECT_TRUE(std::holds_alternative<ProtocolError>(parse_server_message(text))) << text;
  }
}

// The server parses the canonical grab without building a JSON tree; that fast
// path must agree with the full parser on everything (the same text with a space
// added takes the full path).
TEST(Messages, CanonicalGrabFastPathAgreesWithTheFullParser) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-12.0, 12.0);
  int fast_ok = 0, refused = 0;
  auto check = [&](const std::string& canonical) {
    std::string spaced = canonical;
    spaced.insert(1, " ");
    const ClientMessage a = parse_client_message(canonical);
    const ClientMessage b = parse_client_message(spaced);
    ASSERT_EQ(a.index(), b.index()) << canonical;
    if (const auto* ga = std::get_if<Grab>(&a)) {
      const auto& gb = std::get<Grab>(b);
      EXPECT_EQ(ga->seq, gb.seq) << canonical;
      EXPECT_EQ(ga->x, gb.x) << canonical;
      EXPECT_EQ(ga->y, gb.y) << canonical;
      EXPECT_EQ(ga->corner, gb.corner) << canonical;
      ++fast_ok;
    } else {
      const auto& ea = std::get<ProtocolError>(a);
      const auto& eb = std::get<ProtocolError>(b);
      EXPECT_EQ(ea.code, eb.code) << canonical;
      ++refused;
    }
  };
  char buf[160];
  for (int k = 0; k < 2000; ++k) {
    const double x = u(rng), y = u(rng);
    const unsigned seq = static_cast<unsigned>(rng());
    const char* corner = k % 3 == 0   ? ""
                         : k % 3 == 1 ? R"(,"corner":"top")"
                                      : R"(,"corner":"bottom")";
    std::snprintf(buf, sizeof buf, R"({"type":"grab","seq":%u,"x":%.*g,"y":%.6e%s})", seq,
                  1 + k % 17, x, y, corner);
    check(buf);
  }
  for (const char* odd :
       {R"({"type":"grab","seq":01,"x":0.1,"y":0})",
        R"({"type":"grab","seq":4294967296,"x":0.1,"y":0})",
        R"({"type":"grab","seq":4294967295,"x":0.1,"y":0})",
        R"({"type":"grab","seq":-1,"x":0.1,"y":0})", R"({"type":"grab","seq":1.0,"x":0.1,"y":0})",
        R"({"type":"grab","seq":1,"x":.1,"y":0})", R"({"type":"grab","seq":1,"x":1.,"y":0})",
        R"({"type":"grab","seq":1,"x":+1,"y":0})", R"({"type":"grab","seq":1,"x":1e999,"y":0})",
        R"({"type":"grab","seq":1,"x":-0,"y":1E-3})",
        R"({"type":"grab","seq":1,"x":0.1,"y":0,"corner":"left"})",
        R"({"type":"grab","seq":1,"x":0.1,"y":0,"y":1})",
        R"({"type":"grab","seq":1,"x":0.1,"y":0}x)", R"({"type":"grab","seq":1,"x":NaN,"y":0})"}) {
    check(odd);
  }
  EXPECT_GT(fast_ok, 1000);
  EXPECT_GT(refused, 100);
}

}  // namespace
}  // namespace pageturn::protocol
