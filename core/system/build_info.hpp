#pragma once
// Versions of the libraries this build links, for `cortexflow --version` and bug reports.

#include <map>
#include <string>

namespace cortexflow::system {

[[nodiscard]] std::map<std::string, std::string> build_info();

} // namespace cortexflow::system
