// The error a user can fix: bad input or usage. Its message is one line that
// names the source (file or option), the field, the value and what is
// allowed; the command-line tools exit with code 2 on it.
#pragma once

#include <stdexcept>

namespace modalbench {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace modalbench
