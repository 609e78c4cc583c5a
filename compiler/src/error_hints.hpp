#pragma once
// The parameter to change, and a value to try, appended to errors a parameter can fix: one
// place for planemapc build and planemapc batch.
#include <string>

#include "planemap/compiler/config.hpp"
#include "planemap/compiler/pipeline.hpp"

namespace planemap::compiler {

/// A config error (a bad key or value) with the key's default or the nearest key to an unknown one.
std::string withConfigHint(const std::string& message);

/// A compile failure a parameter can fix (no surface found, a cloud the filters emptied, a grid
/// too large, every floor dropped as a ceiling) with that parameter and a value to try; other
/// messages unchanged.
std::string withCompileHint(const std::string& message, const CompilerConfig& config, const CompileReport& report);

}  // namespace planemap::compiler
