#pragma once
// Bytes the user gave (a field's text, a file's first line, a file name) made safe to print in a
// message: printable ASCII as is, backslash, control bytes (ESC ...) and bytes >= 0x80 as \xNN,
// cut after `max_bytes` input bytes with "...". A terminal never sees a raw control sequence,
// and a 10 MB line never becomes a 40 MB message.
#include <cstddef>
#include <string>
#include <string_view>

namespace gapf {

std::string quoteUserBytes(std::string_view bytes, std::size_t max_bytes = 80);

}  // namespace gapf
