#include "gapf/common/atomic_file.hpp"
#include "gapf/common/input_error.hpp"
#include "gapf/pipeline/batch_safety.hpp"
#include "gapf/pipeline/commands.hpp"

#include <exception>
#include <ostream>

namespace gapf::pipeline {

int exitCodeOfCurrentException(std::ostream& err) {
  try {
    throw;
  } catch (const Interrupted& e) {
    return 128 + e.signal();  // gapf run logged where it stopped: 130 (SIGINT) / 143 (SIGTERM)
  } catch (const gapf::InputError& e) {
    err << "gapf: error: " << e.what() << "\n";
    return 2;
  } catch (const gapf::OutputError& e) {
    err << "gapf: error: " << e.what() << "\n";
    return e.usage() ? 2 : 4;  // 4 = an output could not be written (disk full, I/O)
  } catch (const std::exception& e) {
    err << "gapf: internal error: " << e.what() << "\n";
    return 3;
  } catch (...) {
    err << "gapf: internal error: an exception that is not a std::exception\n";
    return 3;
  }
}

}  // namespace gapf::pipeline
