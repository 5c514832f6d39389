// The one exception type Patchwork throws at its boundaries (config, files, command line).
// Its message is meant for the user: it names what is wrong, where, and what is allowed.
#pragma once

#include <stdexcept>
#include <string>

namespace patchwork {

class Error : public std::runtime_error {
public:
    explicit Error(const std::string& message) : std::runtime_error(message) {}
};

} // namespace patchwork
