// The mapping configuration's "srt" section reaches every SrtConfig field (skip_bad_blocks and
// altitude_m too), and a block with a broken field is then fatal.
#include "gapf/common/input_error.hpp"
#include "gapf/mapping/config.hpp"

#include <gtest/gtest.h>

using namespace gapf::mapping;

TEST(MappingConfigSrt, ReadsEveryField) {
  const MappingConfig c = parseMappingConfig(
      R"({"srt": {"allow_truncated_last_block": false, "skip_no_fix": false, "skip_bad_blocks": false, "altitude_m": 42}})", "m.json");
  EXPECT_FALSE(c.srt.allow_truncated_last_block);
  EXPECT_FALSE(c.srt.skip_no_fix);
  EXPECT_FALSE(c.srt.skip_bad_blocks);
  ASSERT_TRUE(c.srt.altitude_m);
  EXPECT_DOUBLE_EQ(*c.srt.altitude_m, 42.0);
  const MappingConfig d = parseMappingConfig("{}", "m.json");
  EXPECT_TRUE(d.srt.skip_bad_blocks);
  EXPECT_FALSE(d.srt.altitude_m);
  EXPECT_THROW(parseMappingConfig(R"({"srt": {"altitude_m": "high"}})", "m.json"), gapf::InputError);
  EXPECT_THROW(parseMappingConfig(R"({"srt": {"skip_bad": true}})", "m.json"), gapf::InputError);
}

TEST(MappingConfigSrt, SkipBadBlocksFalseMakesABrokenBlockFatal) {
  const std::string text =
      "1\n00:00:00,000 --> 00:00:01,000\n[latitude: 47.0] [longitude: 8.0] [rel_alt: 30]\n\n"
      "2\n00:00:01,000 --> 00:00:02,000\n[latitude: 4x.0] [longitude: 8.0] [rel_alt: 30]\n\n"
      "3\n00:00:02,000 --> 00:00:03,000\n[latitude: 47.0001] [longitude: 8.0] [rel_alt: 30]\n";
  EXPECT_EQ(parseSrt(text, "s.srt").info.skipped.size(), 1u);
  const MappingConfig strict = parseMappingConfig(R"({"srt": {"skip_bad_blocks": false}})", "m.json");
  try {
    parseSrt(text, "s.srt", strict.srt);
    ADD_FAILURE() << "a broken block was skipped";
  } catch (const gapf::InputError& e) {
    EXPECT_EQ(e.file(), "s.srt");
    EXPECT_EQ(e.line(), 7);  // the line with the broken latitude
  }
}

// Pose files' errors carry the file and the line apart (CSV and JSON lines), the message as before.
TEST(MappingConfigSrt, PoseFileErrorsCarryTheLine) {
  for (const auto& [text, csv] : {std::pair<std::string, bool>{"frame,t,x,y,z\na.png,0,1,2,3\nb.png,1,1,x,3\n", true},
                                  {"{\"frame\": \"a.png\", \"enu\": [1, 2, 3]}\n{\"frame\": \"b.png\"}\n", false}}) {
    try {
      parsePoseFile(text, "poses", csv);
      ADD_FAILURE() << "accepted: " << text;
    } catch (const gapf::InputError& e) {
      EXPECT_EQ(e.file(), "poses");
      EXPECT_EQ(e.line(), csv ? 3 : 2);
      EXPECT_EQ(std::string(e.what()).rfind("poses:" + std::to_string(csv ? 3 : 2) + ": ", 0), 0u) << e.what();
    }
  }
}
