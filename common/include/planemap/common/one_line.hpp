#pragma once
// Messages that quote bad input stay one line.
#include <string>

namespace planemap {

/// `text` on one line: line breaks and other control characters (and DEL) as \xNN, so that
/// a message quoting bad input (a key, a value, a YAML parser's excerpt) stays one line.
std::string oneLine(const std::string& text);

}  // namespace planemap
