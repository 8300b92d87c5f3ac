// Fuzz-style robustness of the SRT reader: 10,000 seeded random mutations of each vendored sample
// (tests/data/dji-srt-parser/) never crash or hang; each either parses into a sane track or throws
// gapf::InputError whose message starts "file:line: " (gapf exits 2 with it).
//
// Each mutation works on a run of up to 6 consecutive blocks of the sample (from a random block,
// or from the file's start one time in eight, to keep a BOM and the first-block rules in play):
// 10^4 parses of the whole 85 KB files would cost minutes, and a reader that handles every block
// run handles the file they make up. 1 to 4 edits per input: a random byte, a deleted range, an
// inserted DJI-ish token, a duplicated range, a cut, a changed digit.
#include "gapf/common/input_error.hpp"
#include "gapf/mapping/telemetry.hpp"

#include "gapf/common/atomic_file.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <random>
#include <regex>

using namespace gapf;
using namespace gapf::mapping;
namespace fs = std::filesystem;

namespace {

const fs::path kDir = fs::path(GAPF_TEST_DATA_DIR) / "dji-srt-parser";
constexpr int kMutationsPerFile = 10000;

const char* const kTokens[] = {"N/A", "n/a", "\r", "\n", "\n\n", "\r\n\r\n", "0", "9", "-", ".", ",", "(", ")", "[", "]",
                               ":", " : ", "-->", " --> ", "\xB0", "\xC2\xB0", "\xEF\xBB\xBF", "1e999", "nan", "inf",
                               "GPS(", "GPS(36.6,-6.1,0.0M)", "[latitude: ", "[longtitude : ", "[altitude: ", "rel_alt: ",
                               "abs_alt: ", "BAROMETER:", "H ", "m", "M", "HOME(", "F.PRY (", "G.PRY (", "gb_pitch: -120",
                               "<font>", "<", ">", "00:00:00,000 --> 00:00:01,000", "2020-08-12 08:55:21,745,078",
                               "DiffTime : 40ms", "99999999999", "\0", "\xFF\xFE"};

// Byte offsets where each block starts (a line holding only a number after a blank line or BOF).
std::vector<std::size_t> blockStarts(const std::string& s) {
  std::vector<std::size_t> out;
  std::size_t pos = 0;
  bool after_blank = true;
  while (pos < s.size()) {
    std::size_t end = s.find('\n', pos);
    if (end == std::string::npos) end = s.size();
    std::string line = s.substr(pos, end - pos);
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
    if (line.rfind("\xEF\xBB\xBF", 0) == 0) line = line.substr(3);
    const bool number = !line.empty() && line.find_first_not_of("0123456789") == std::string::npos;
    if (after_blank && number) out.push_back(pos);
    after_blank = line.empty();
    pos = end + 1;
  }
  return out;
}

std::string mutate(const std::string& sample, const std::vector<std::size_t>& starts, std::mt19937_64& rng) {
  auto uniform = [&](std::size_t lo, std::size_t hi) { return std::uniform_int_distribution<std::size_t>(lo, hi)(rng); };
  std::string s;
  if (starts.empty()) {
    s = sample;
  } else {
    const std::size_t first = uniform(0, 7) == 0 ? 0 : uniform(0, starts.size() - 1);
    const std::size_t last = std::min(starts.size(), first + uniform(1, 6));
    const std::size_t from = first == 0 ? 0 : starts[first];
    const std::size_t to = last < starts.size() ? starts[last] : sample.size();
    s = sample.substr(from, to - from);
  }
  const std::size_t edits = uniform(1, 4);
  for (std::size_t e = 0; e < edits; ++e) {
    const std::size_t at = s.empty() ? 0 : uniform(0, s.size() - 1);
    switch (uniform(0, 5)) {
      case 0:
        if (!s.empty()) s[at] = static_cast<char>(uniform(0, 255));
        break;
      case 1:
        if (!s.empty()) s.erase(at, uniform(1, 20));
        break;
      case 2: {
        const char* tok = kTokens[uniform(0, std::size(kTokens) - 1)];
        s.insert(at, tok[0] == '\0' ? std::string(1, '\0') : std::string(tok));
        break;
      }
      case 3:
        if (!s.empty()) s.insert(at, s.substr(uniform(0, s.size() - 1), uniform(1, 40)));
        break;
      case 4:
        s.resize(at);
        break;
      case 5: {
        const std::size_t d = s.find_first_of("0123456789", at);
        if (d != std::string::npos) s[d] = static_cast<char>('0' + uniform(0, 9));
        break;
      }
    }
  }
  return s;
}

std::string printable(const std::string& s) {
  std::string out;
  for (unsigned char c : s.substr(0, 600)) {
    if (c == '\n') out += "\\n\n";
    else if (c >= 32 && c < 127) out.push_back(static_cast<char>(c));
    else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02X", c);
      out += buf;
    }
  }
  return out;
}

}  // namespace

TEST(SrtFuzz, MutatedSamplesParseOrFailWithFileAndLine) {
  std::vector<fs::path> samples;
  for (const auto& e : fs::directory_iterator(kDir)) {
    std::string ext = e.path().extension().string();
    if (ext == ".SRT" || ext == ".srt") samples.push_back(e.path());
  }
  std::sort(samples.begin(), samples.end());
  ASSERT_GE(samples.size(), 14u);
  const std::regex message(R"(^fuzz\.srt:[0-9]+: .+)");
  const auto t0 = std::chrono::steady_clock::now();
  long parsed = 0, refused = 0;
  std::uint64_t seed = 20261216;
  for (const auto& path : samples) {
    SCOPED_TRACE(path.filename().string());
    const std::string sample = readFile(path);
    const auto starts = blockStarts(sample);
    std::mt19937_64 rng(seed++);
    for (int k = 0; k < kMutationsPerFile; ++k) {
      const std::string input = mutate(sample, starts, rng);
      try {
        TelemetryTrack t = parseSrt(input, "fuzz.srt");
        ++parsed;
        ASSERT_FALSE(t.poses().empty());
        for (std::size_t i = 0; i < t.poses().size(); ++i) {
          const FramePose& p = t.poses()[i];
          ASSERT_TRUE(p.geodetic);
          ASSERT_LE(std::abs(p.geodetic->lat_deg), 90.0);
          ASSERT_LE(std::abs(p.geodetic->lon_deg), 180.0);
          ASSERT_TRUE(std::isfinite(p.geodetic->alt_m) && std::isfinite(p.t) && std::isfinite(p.heading_deg) &&
                      std::isfinite(p.pitch_deg) && std::isfinite(p.roll_deg))
              << printable(input);
          if (i > 0 && t.hasTime()) {
            ASSERT_GT(p.t, t.poses()[i - 1].t);
          }
        }
        try {
          t.resolve(geoFrameFor(t));  // what gapf run does next
        } catch (const gapf::InputError& e) {
          ASSERT_TRUE(std::regex_search(e.what(), message)) << e.what() << "\n" << printable(input);
        }
      } catch (const gapf::InputError& e) {
        ++refused;
        ASSERT_TRUE(std::regex_search(e.what(), message)) << "message without file:line: " << e.what() << "\n"
                                                          << printable(input);
      } catch (const std::exception& e) {
        FAIL() << "unexpected " << typeid(e).name() << ": " << e.what() << "\n" << printable(input);
      }
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("SrtFuzz: %ld inputs parsed, %ld refused with file:line, %.1f s\n", parsed, refused, seconds);
  EXPECT_GT(parsed, 0);
  EXPECT_GT(refused, 0);
}
