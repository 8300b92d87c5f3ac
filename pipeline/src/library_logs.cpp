// Third-party chatter off the terminal (commands.hpp, configureLibraryLogs).
#include "gapf/pipeline/commands.hpp"

#include <opencv2/core/utils/logger.hpp>

#include <cstdlib>

namespace gapf::pipeline {

void configureLibraryLogs(bool verbose) {
  cv::utils::logging::setLogLevel(verbose ? cv::utils::logging::LOG_LEVEL_WARNING : cv::utils::logging::LOG_LEVEL_SILENT);
  // OpenCV's FFmpeg backend reads this once, when it is first used: AV_LOG_QUIET (-8), else
  // FFmpeg's errors ("moov atom not found") go to stderr before gapf's own message. A value the
  // user set is kept.
  if (!verbose) ::setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", 0);
}

}  // namespace gapf::pipeline
