// What names the channels outside the code cannot drift from the channel table: the Foxglove
// layout (monitor/layouts/exo-foxglove-layout.json) plots only fields that exist, and
// docs/live_channels.md shows the table the code has.
#include "live_channels/channel_table.h"

#include <gtest/gtest.h>

#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <string>

namespace exo::live {
namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

void collect_leaves(const nlohmann::json& node, std::multiset<std::string>& leaves) {
  if (node.is_string()) {
    leaves.insert(node.get<std::string>());
    return;
  }
  ASSERT_TRUE(node.is_object()) << node.dump();
  EXPECT_TRUE(node["direction"] == "row" || node["direction"] == "column") << node.dump();
  collect_leaves(node.at("first"), leaves);
  collect_leaves(node.at("second"), leaves);
}

TEST(LiveChannelTable, FoxgloveLayoutNamesOnlyTopicsAndFieldsOfTheTable) {
  const nlohmann::json layout =
      nlohmann::json::parse(read_text(EXO_SOURCE_DIR "/monitor/layouts/exo-foxglove-layout.json"));
  std::map<std::string, std::map<std::string, std::string>> fields_by_topic;  // topic -> field -> type
  for (const ChannelDescription& d : channel_table()) {
    for (const FieldDescription& f : d.fields) {
      fields_by_topic[d.cdr_topic][f.ros2_name] = std::string(f.ros2_type);  // CDR: the ros2msg names
      fields_by_topic[d.json_topic][std::string(f.name)] = std::string(f.ros2_type);
    }
  }
  for (const char* key : {"configById", "globalVariables", "userNodes", "playbackConfig", "layout"}) {
    EXPECT_TRUE(layout.contains(key)) << key;
  }
  // Every panel is placed exactly once and every placed panel is configured.
  std::multiset<std::string> leaves;
  collect_leaves(layout.at("layout"), leaves);
  std::multiset<std::string> configured;
  for (const auto& [id, config] : layout.at("configById").items()) configured.insert(id);
  EXPECT_EQ(leaves, configured);

  const std::regex path_pattern(R"(^(/exo/[a-z0-9_/]+)\.([A-Za-z0-9_]+)$)");
  std::size_t plotted = 0;
  std::size_t raw = 0;
  for (const auto& [id, config] : layout.at("configById").items()) {
    SCOPED_TRACE(id);
    const std::string type = id.substr(0, id.find('!'));
    if (type == "Plot") {
      ASSERT_FALSE(config.at("paths").empty());
      for (const nlohmann::json& path : config.at("paths")) {
        const std::string value = path.at("value");
        std::smatch match;
        ASSERT_TRUE(std::regex_match(value, match, path_pattern)) << value;
        const std::string topic = match[1], field = match[2];
        ASSERT_TRUE(fields_by_topic.contains(topic)) << value << ": no such topic";
        ASSERT_TRUE(fields_by_topic[topic].contains(field)) << value << ": no such field";
        EXPECT_EQ(fields_by_topic[topic][field].find("[]"), std::string::npos) << value << ": not a number";
        EXPECT_NE(fields_by_topic[topic][field], "string") << value << ": not a number";
        // The messages carry no header: the message's own timestamp (t_s) is its receive time.
        EXPECT_EQ(path.at("timestampMethod"), "receiveTime") << value;
        EXPECT_EQ(path.at("enabled"), true) << value;
        ++plotted;
      }
    } else if (type == "RawMessages") {
      const std::string topic = config.at("topicPath");
      EXPECT_TRUE(fields_by_topic.contains(topic)) << topic << ": no such topic";
      ++raw;
    } else {
      ADD_FAILURE() << "a panel type the test does not check: " << type;
    }
  }
  EXPECT_GT(plotted, 0u);
  EXPECT_GT(raw, 0u);
}

TEST(LiveChannelTable, DocumentationShowsTheTableTheCodeHas) {
  const std::string doc = read_text(EXO_SOURCE_DIR "/docs/live_channels.md");
  const std::string table = channel_table_markdown();
  EXPECT_NE(doc.find(table), std::string::npos)
      << "docs/live_channels.md does not contain the channel table; it should read:\n"
      << table;
}

TEST(LiveChannelTable, TopicsAreDistinct) {
  std::set<std::string> topics;
  for (const ChannelDescription& d : channel_table()) {
    EXPECT_TRUE(topics.insert(d.cdr_topic).second) << d.cdr_topic;
    EXPECT_TRUE(topics.insert(d.json_topic).second) << d.json_topic;
  }
  EXPECT_EQ(topics.size(), 2 * channel_count);
}

}  // namespace
}  // namespace exo::live
