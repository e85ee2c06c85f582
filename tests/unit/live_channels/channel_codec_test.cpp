// The channels' schemas against the contract (docs/live_channels.md), and their CDR and JSON
// encodings read back by readers that share nothing with the encoders: CdrTestReader driven by
// the contract's field list, and nlohmann's JSON parser.
#include "live_channels/channel_codec.h"

#include <gtest/gtest.h>

#include <bit>
#include <cctype>
#include <map>
#include <set>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "allocation_guard.h"
#include "cdr_test_reader.h"
#include "channel_values.h"
#include "live_channels/live_publisher.h"
#include "live_server/live_server.h"

namespace exo::live {
namespace {

using testing::CdrTestReader;
using testing::NamedValue;
using testing::Value;
using testing::filled;
using testing::values_of;

// The contract's field lists, written out by hand (the spec's tables).
const std::map<std::string, std::string>& contract() {
  static const std::map<std::string, std::string> text{
      {"tracking",
       "uint64 k\nfloat64 t_s\nfloat64 x1_ref_rad\nfloat64 x1_rad\nfloat64 e1_rad\nfloat64 x3_ref_rad\n"
       "float64 x3_rad\nfloat64 e3_rad\n"},
      {"estimates",
       "uint64 k\nfloat64 t_s\nfloat64 x1_rad\nfloat64 x2_rad_s\nfloat64 x3_rad\nfloat64 x4_rad_s\n"
       "float64 x1_hat_rad\nfloat64 x2_hat_rad_s\nfloat64 x3_hat_rad\nfloat64 x4_hat_rad_s\n"},
      {"disturbances", "uint64 k\nfloat64 t_s\nfloat64 d1_Nm\nfloat64 d2_Nm\nfloat64 d1_hat_Nm\nfloat64 d2_hat_Nm\n"},
      {"errors",
       "uint64 k\nfloat64 t_s\nfloat64 e1_rad\nfloat64 e3_rad\nfloat64 x1_error_rad\nfloat64 x2_error_rad_s\n"
       "float64 x3_error_rad\nfloat64 x4_error_rad_s\nfloat64 d1_error_Nm\nfloat64 d2_error_Nm\n"},
      {"torques",
       "uint64 k\nfloat64 t_s\nfloat64 u1_Nm\nfloat64 u2_Nm\nfloat64 applied_u1_Nm\nfloat64 applied_u2_Nm\n"
       "uint8 torque_saturated\nuint8 safe_stage\n"},
      {"surfaces", "uint64 k\nfloat64 t_s\nfloat64 s1_rad_s\nfloat64 s2_rad_s\n"},
      {"latency",
       "uint64 k\nfloat64 t_s\nfloat64 loop_round_trip_us\nuint8 command_received\nuint8 command_on_time\n"
       "uint64 deadline_misses\nuint64 watchdog_trips\n"},
      {"loop_histogram",
       "float64 t_s\nuint64 samples\nfloat64 p50_us\nfloat64 p99_us\nfloat64 max_us\nfloat64[] bin_upper_us\n"
       "uint64[] counts\n"},
      {"status",
       "string role\nstring state\nstring realtime_settings\nint64 pid\nuint64 samples_processed\n"
       "uint64 deadline_misses\nuint64 lost_samples\nuint64 watchdog_trips\nuint64 failed_writes\n"
       "uint64 foreign_inputs\nuint8 safe_stage\nuint8 estop_engaged\n"},
      {"monitor",
       "uint64 rows\nuint64 samples_lost\nuint64 expected_samples\nuint64 live_clients\n"
       "uint64 live_dropped_decimated\nuint64 live_dropped_backpressure\nuint64 live_stall_disconnects\n"
       "uint64 live_messages_sent\n"},
  };
  return text;
}

struct ContractField {
  std::string type, name;
};
std::vector<ContractField> contract_fields(const std::string& channel) {
  std::vector<ContractField> fields;
  std::istringstream lines(contract().at(channel));
  for (ContractField f; lines >> f.type >> f.name;) fields.push_back(f);
  return fields;
}

template <typename F>
void for_each_channel(F&& f) {
  [&f]<typename... Ms>(std::tuple<Ms...>*) { (f(static_cast<Ms*>(nullptr)), ...); }(
      static_cast<AllChannels*>(nullptr));
}

bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

/// Decodes `bytes` by the contract's field list and compares each value to the message's.
template <typename M>
void expect_cdr_decodes_to(const M& message, std::span<const std::byte> bytes) {
  const std::string name(M::channel.name);
  SCOPED_TRACE(name);
  CdrTestReader reader(bytes);
  EXPECT_EQ(reader.header(), (std::vector<std::uint8_t>{0x00, 0x01, 0x00, 0x00}));
  const std::vector<NamedValue> values = values_of(message);
  const std::vector<ContractField> fields = contract_fields(name);
  ASSERT_EQ(values.size(), fields.size());
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const ContractField& f = fields[i];
    SCOPED_TRACE(f.name);
    ASSERT_EQ(values[i].name, f.name);
    const Value& v = values[i].value;
    if (f.type == "uint64") {
      EXPECT_EQ(reader.u64(), std::get<std::uint64_t>(v));
    } else if (f.type == "int64") {
      EXPECT_EQ(reader.i64(), std::get<std::int64_t>(v));
    } else if (f.type == "uint8") {
      EXPECT_EQ(reader.u8(), std::get<std::uint8_t>(v));
    } else if (f.type == "float64") {
      const double d = reader.f64();
      EXPECT_TRUE(same_bits(d, std::get<double>(v))) << d << " != " << std::get<double>(v);
    } else if (f.type == "string") {
      EXPECT_EQ(reader.string(), std::get<std::string>(v));
    } else if (f.type == "float64[]") {
      const auto& expected = std::get<std::vector<double>>(v);
      ASSERT_EQ(reader.u32(), expected.size());
      for (double e : expected) EXPECT_TRUE(same_bits(reader.f64(), e));
    } else if (f.type == "uint64[]") {
      const auto& expected = std::get<std::vector<std::uint64_t>>(v);
      ASSERT_EQ(reader.u32(), expected.size());
      for (std::uint64_t e : expected) EXPECT_EQ(reader.u64(), e);
    } else {
      FAIL() << "the contract names an unknown type " << f.type;
    }
  }
  EXPECT_TRUE(reader.at_end()) << "trailing bytes after " << reader.position();
  EXPECT_TRUE(reader.padding_was_zero());
}

/// Parses `text` and compares each member (in order) to the message's values.
template <typename M>
void expect_json_parses_to(const M& message, std::string_view text) {
  SCOPED_TRACE(std::string(M::channel.name));
  const nlohmann::ordered_json j = nlohmann::ordered_json::parse(text);
  ASSERT_TRUE(j.is_object());
  const std::vector<NamedValue> values = values_of(message);
  const std::vector<ContractField> fields = contract_fields(std::string(M::channel.name));
  ASSERT_EQ(j.size(), fields.size());
  std::size_t i = 0;
  for (auto item = j.begin(); item != j.end(); ++item) {
    const std::string& key = item.key();
    const nlohmann::ordered_json& member = item.value();
    SCOPED_TRACE(key);
    ASSERT_EQ(key, fields[i].name);
    const Value& v = values[i].value;
    if (const auto* d = std::get_if<double>(&v)) {
      if (std::isfinite(*d)) {
        ASSERT_TRUE(member.is_number());
        EXPECT_TRUE(same_bits(member.get<double>(), *d)) << member.dump() << " != " << *d;
      } else {
        EXPECT_TRUE(member.is_null()) << member.dump();
      }
    } else if (const auto* u = std::get_if<std::uint64_t>(&v)) {
      ASSERT_TRUE(member.is_number_unsigned()) << member.dump();
      EXPECT_EQ(member.get<std::uint64_t>(), *u);
    } else if (const auto* s = std::get_if<std::int64_t>(&v)) {
      ASSERT_TRUE(member.is_number_integer()) << member.dump();
      EXPECT_EQ(member.get<std::int64_t>(), *s);
    } else if (const auto* b = std::get_if<std::uint8_t>(&v)) {
      ASSERT_TRUE(member.is_number_unsigned()) << member.dump();
      EXPECT_EQ(member.get<unsigned>(), *b);
    } else if (const auto* str = std::get_if<std::string>(&v)) {
      EXPECT_EQ(member.get<std::string>(), *str);
    } else if (const auto* ds = std::get_if<std::vector<double>>(&v)) {
      ASSERT_TRUE(member.is_array());
      ASSERT_EQ(member.size(), ds->size());
      for (std::size_t e = 0; e < ds->size(); ++e) {
        if (std::isfinite((*ds)[e])) {
          EXPECT_TRUE(same_bits(member[e].get<double>(), (*ds)[e]));
        } else {
          EXPECT_TRUE(member[e].is_null());
        }
      }
    } else {
      const auto& us = std::get<std::vector<std::uint64_t>>(v);
      ASSERT_EQ(member.size(), us.size());
      for (std::size_t e = 0; e < us.size(); ++e) EXPECT_EQ(member[e].get<std::uint64_t>(), us[e]);
    }
    ++i;
  }
}

// ROS 2 field names are lower case: the contract's d1_Nm is d1_nm in the ros2msg schema.
std::string lower_case(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

TEST(LiveChannels, Ros2msgSchemasAreTheContractsFieldListsInLowerCase) {
  std::size_t channels = 0;
  for_each_channel([&]<typename M>(M*) {
    ++channels;
    const std::string name(M::channel.name);
    ASSERT_TRUE(contract().contains(name)) << name << " is not a channel of the contract";
    EXPECT_EQ(ros2msg_schema<M>(), lower_case(contract().at(name))) << name;
  });
  EXPECT_EQ(channels, contract().size());
  EXPECT_EQ(ros2msg_schema<msg::Disturbances>(),
            "uint64 k\nfloat64 t_s\nfloat64 d1_nm\nfloat64 d2_nm\nfloat64 d1_hat_nm\nfloat64 d2_hat_nm\n");
}

TEST(LiveChannels, Ros2FieldNamesFollowTheRos2RuleAndStayDistinct) {
  for (const char* good : {"k", "t_s", "x2_rad_s", "p50_us", "d1_hat_nm", "a1_2b"}) {
    EXPECT_TRUE(is_ros2_field_name(good)) << good;
  }
  for (const char* bad : {"", "d1_Nm", "_k", "k_", "a__b", "1k", "K", "a-b"}) {
    EXPECT_FALSE(is_ros2_field_name(bad)) << bad;
  }
  EXPECT_EQ(ros2_field_name("applied_u1_Nm"), "applied_u1_nm");
  EXPECT_THROW((void)ros2_field_name("bad__name"), std::logic_error);
  for_each_channel([&]<typename M>(M*) {
    std::set<std::string> names;
    for_each_field<M>([&](std::string_view field, std::string_view) {
      EXPECT_TRUE(names.insert(ros2_field_name(field)).second) << M::channel.name << "." << field;
    });
  });
}

TEST(LiveChannels, TopicsAndSchemaNamesFollowTheContract) {
  EXPECT_EQ(cdr_topic(msg::Tracking::channel), "/exo/tracking");
  EXPECT_EQ(json_topic(msg::Tracking::channel), "/exo/tracking/json");
  EXPECT_EQ(ros2msg_schema_name(msg::LoopHistogram::channel), "exo_live/msg/LoopHistogram");
  EXPECT_EQ(json_schema_name(msg::LoopHistogram::channel), "exo_live/LoopHistogram");
}

TEST(LiveChannels, JsonSchemasRequireExactlyTheContractsFields) {
  for_each_channel([&]<typename M>(M*) {
    const std::string name(M::channel.name);
    SCOPED_TRACE(name);
    const nlohmann::json schema = nlohmann::json::parse(json_schema<M>());
    EXPECT_EQ(schema["type"], "object");
    EXPECT_EQ(schema["title"], json_schema_name(M::channel));
    EXPECT_EQ(schema["additionalProperties"], false);
    std::vector<std::string> required = schema["required"];
    std::vector<std::string> expected;
    for (const ContractField& f : contract_fields(name)) {
      expected.push_back(f.name);
      const nlohmann::json& property = schema["properties"][f.name];
      if (f.type == "float64") {
        EXPECT_EQ(property["type"], "number");
      } else if (f.type == "string") {
        EXPECT_EQ(property["type"], "string");
      } else if (f.type.ends_with("[]")) {
        EXPECT_EQ(property["type"], "array");
        EXPECT_EQ(property["items"]["type"], f.type == "float64[]" ? "number" : "integer");
      } else {
        EXPECT_EQ(property["type"], "integer");
      }
    }
    EXPECT_EQ(required, expected);
    EXPECT_EQ(schema["properties"].size(), expected.size());
  });
}

TEST(LiveChannels, CdrDecodesToTheMessageBitForBit) {
  for (std::uint32_t seed = 1; seed <= 50; ++seed) {
    for_each_channel([&]<typename M>(M*) {
      const M message = filled<M>(seed);
      std::array<std::byte, LivePublisher::buffer_bytes> buffer{};
      const std::size_t bytes = encode_cdr(message, std::span<std::byte>(buffer));
      ASSERT_GT(bytes, 0u);
      expect_cdr_decodes_to(message, std::span<const std::byte>(buffer.data(), bytes));
    });
  }
}

TEST(LiveChannels, JsonParsesToTheMessageBitForBitWithNullForNonFinite) {
  for (std::uint32_t seed = 1; seed <= 50; ++seed) {
    for_each_channel([&]<typename M>(M*) {
      const M message = filled<M>(seed);
      std::array<char, LivePublisher::buffer_bytes> buffer{};
      const std::size_t bytes = encode_json(message, std::span<char>(buffer));
      ASSERT_GT(bytes, 0u);
      expect_json_parses_to(message, std::string_view(buffer.data(), bytes));
    });
  }
}

TEST(LiveChannels, JsonWritesUnknownAsNullAndKeepsTheSignOfZero) {
  msg::Surfaces s;
  s.k = 7;
  s.t_s = 0.007;
  s.s1_rad_s = std::numeric_limits<double>::quiet_NaN();
  s.s2_rad_s = -0.0;
  std::array<char, 256> buffer{};
  const std::size_t bytes = encode_json(s, std::span<char>(buffer));
  EXPECT_EQ(std::string_view(buffer.data(), bytes), R"({"k":7,"t_s":0.007,"s1_rad_s":null,"s2_rad_s":-0.0})");
}

// Hand-computed layout: offsets from the start of the payload (header = bytes 0..3; alignment
// is relative to byte 4).
TEST(LiveChannels, CdrLayoutOfTorquesIsTheHandComputedOne) {
  msg::Torques t;
  t.k = 0x0102030405060708;
  t.t_s = 1.5;
  t.u1_Nm = -2.0;
  t.u2_Nm = 0.25;
  t.applied_u1_Nm = 3.0;
  t.applied_u2_Nm = -4.0;
  t.torque_saturated = 1;
  t.safe_stage = 2;
  std::array<std::byte, 128> buffer{};
  ASSERT_EQ(encode_cdr(t, std::span<std::byte>(buffer)), 54u);  // 4 + 6·8 + 2·1
  const auto at = [&](std::size_t i) { return static_cast<unsigned>(buffer[i]); };
  EXPECT_EQ(at(0), 0x00u);
  EXPECT_EQ(at(1), 0x01u);
  EXPECT_EQ(at(2), 0x00u);
  EXPECT_EQ(at(3), 0x00u);
  EXPECT_EQ(at(4), 0x08u);   // k, little endian
  EXPECT_EQ(at(11), 0x01u);
  EXPECT_EQ(at(19), 0x3fu);  // 1.5 = 0x3FF8000000000000
  EXPECT_EQ(at(18), 0xf8u);
  EXPECT_EQ(at(27), 0xc0u);  // −2.0 = 0xC000000000000000
  EXPECT_EQ(at(52), 1u);     // torque_saturated
  EXPECT_EQ(at(53), 2u);     // safe_stage
}

TEST(LiveChannels, CdrLayoutOfLoopHistogramAlignsTheArraysValuesNotTheirCounts) {
  msg::LoopHistogram h;
  h.t_s = 1.0;
  h.samples = 3;
  h.bin_upper_us.push_back(101.0);
  h.bin_upper_us.push_back(102.0);
  h.counts.push_back(1);
  h.counts.push_back(2);
  std::array<std::byte, 256> buffer{};
  // t_s, samples, p50, p99, max: 4..44; count 44..48; pad to 52 (relative 48); 2 doubles 52..68;
  // count 68..72; pad to 76 (relative 72); 2 uint64 76..92.
  ASSERT_EQ(encode_cdr(h, std::span<std::byte>(buffer)), 92u);
  EXPECT_EQ(static_cast<unsigned>(buffer[44]), 2u);
  for (std::size_t i = 48; i < 52; ++i) EXPECT_EQ(static_cast<unsigned>(buffer[i]), 0u);
  EXPECT_EQ(static_cast<unsigned>(buffer[68]), 2u);
  EXPECT_EQ(static_cast<unsigned>(buffer[76]), 1u);
  EXPECT_EQ(static_cast<unsigned>(buffer[84]), 2u);
  // Empty sequences: the two counts only, no padding for values that are not there.
  msg::LoopHistogram empty;
  ASSERT_EQ(encode_cdr(empty, std::span<std::byte>(buffer)), 52u);
}

TEST(LiveChannels, CdrLayoutOfStatusCountsTheStringsNul) {
  msg::Status s;
  s.role.assign("plant");
  s.state.assign("RUNNING");
  s.pid = -1;
  std::array<std::byte, 256> buffer{};
  const std::size_t bytes = encode_cdr(s, std::span<std::byte>(buffer));
  // role: length 6 at 4, "plant\0" 8..14; state: pad to 16, length 8, "RUNNING\0" 20..28;
  // realtime_settings: length 1 at 28, "\0" at 32; pid: pad to 36 (relative 32), 36..44;
  // six uint64 44..92; two uint8 92, 93.
  ASSERT_EQ(bytes, 94u);
  EXPECT_EQ(static_cast<unsigned>(buffer[4]), 6u);
  EXPECT_EQ(static_cast<char>(buffer[8]), 'p');
  EXPECT_EQ(static_cast<unsigned>(buffer[13]), 0u);
  EXPECT_EQ(static_cast<unsigned>(buffer[16]), 8u);
  EXPECT_EQ(static_cast<char>(buffer[20]), 'R');
  EXPECT_EQ(static_cast<unsigned>(buffer[28]), 1u);
  EXPECT_EQ(static_cast<unsigned>(buffer[36]), 0xffu);
  EXPECT_EQ(static_cast<unsigned>(buffer[43]), 0xffu);
}

// Sets every field to its longest encoding: full strings and arrays; every double as long as
// "-2.2250738585072014e-308" and every integer at its widest.
struct Widest {
  void Visit(const Field<double>& f) { f.value = -2.2250738585072014e-308; }
  void Visit(const Field<std::uint64_t>& f) { f.value = ~std::uint64_t{0}; }
  void Visit(const Field<std::int64_t>& f) { f.value = std::numeric_limits<std::int64_t>::min(); }
  void Visit(const Field<std::uint8_t>& f) { f.value = 255; }
  template <std::size_t N>
  void Visit(const Field<BoundedString<N>>& f) {
    f.value.assign(std::string(N, '\x01'));  // escaped as \u0001: six bytes each
  }
  template <typename T, std::size_t N>
  void Visit(const Field<BoundedArray<T, N>>& f) {
    for (auto& v : f.value.values) {
      if constexpr (std::is_same_v<T, double>) {
        v = -2.2250738585072014e-308;
      } else {
        v = ~std::uint64_t{0};
      }
    }
    f.value.size = N;
  }
};

TEST(LiveChannels, EveryChannelsLongestMessageFitsTheBuffersAndTheServersPayloadLimit) {
  const std::size_t server_limit = LiveServerOptions{}.max_payload_bytes;
  for (std::uint32_t seed = 1; seed <= 20; ++seed) {
    for_each_channel([&]<typename M>(M*) {
      SCOPED_TRACE(std::string(M::channel.name));
      M message = filled<M>(seed, true);
      Widest widest;
      message.Serialize(&widest);
      std::array<std::byte, LivePublisher::buffer_bytes> cdr{};
      std::array<char, LivePublisher::buffer_bytes> json{};
      const std::size_t cdr_bytes = encode_cdr(message, std::span<std::byte>(cdr));
      const std::size_t json_bytes = encode_json(message, std::span<char>(json));
      EXPECT_GT(cdr_bytes, 0u);
      EXPECT_GT(json_bytes, 0u);
      EXPECT_LE(cdr_bytes, server_limit);
      EXPECT_LE(json_bytes, server_limit);
    });
  }
}

TEST(LiveChannels, ABufferOneByteTooShortIsRefused) {
  for_each_channel([&]<typename M>(M*) {
    SCOPED_TRACE(std::string(M::channel.name));
    const M message = filled<M>(3);
    std::array<std::byte, LivePublisher::buffer_bytes> cdr{};
    std::array<char, LivePublisher::buffer_bytes> json{};
    const std::size_t cdr_bytes = encode_cdr(message, std::span<std::byte>(cdr));
    const std::size_t json_bytes = encode_json(message, std::span<char>(json));
    for (std::size_t n = 0; n < cdr_bytes; ++n) {
      EXPECT_EQ(encode_cdr(message, std::span<std::byte>(cdr.data(), n)), 0u) << n;
    }
    for (std::size_t n = 0; n < json_bytes; ++n) {
      EXPECT_EQ(encode_json(message, std::span<char>(json.data(), n)), 0u) << n;
    }
    EXPECT_EQ(encode_cdr(message, std::span<std::byte>(cdr.data(), cdr_bytes)), cdr_bytes);
    EXPECT_EQ(encode_json(message, std::span<char>(json.data(), json_bytes)), json_bytes);
  });
}

TEST(LiveChannels, EncodersAllocateNothing) {
  const auto histogram = filled<msg::LoopHistogram>(5, true);
  const auto status = filled<msg::Status>(5, true);
  const auto tracking = filled<msg::Tracking>(5);
  std::array<std::byte, LivePublisher::buffer_bytes> cdr{};
  std::array<char, LivePublisher::buffer_bytes> json{};
  std::size_t total = 0;
  exo::testing::AllocationGuard guard;
  total += encode_cdr(histogram, std::span<std::byte>(cdr)) + encode_json(histogram, std::span<char>(json));
  total += encode_cdr(status, std::span<std::byte>(cdr)) + encode_json(status, std::span<char>(json));
  total += encode_cdr(tracking, std::span<std::byte>(cdr)) + encode_json(tracking, std::span<char>(json));
  EXPECT_EQ(guard.allocations(), 0u);
  EXPECT_GT(total, 0u);
}

}  // namespace
}  // namespace exo::live
