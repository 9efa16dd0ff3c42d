// What the records' tests share: a file written in a folder of the test
// binary's own, and the message a reader throws.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.h"

namespace modalbench::testing {

/// `text` written to `name` in the temporary folder `folder`.
inline std::filesystem::path temp_file(const std::string& folder, const std::string& name,
                                       const std::string& text) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / folder;
  std::filesystem::create_directories(dir);
  const std::filesystem::path p = dir / name;
  std::ofstream(p) << text;
  return p;
}

/// The message of the InputError `f` throws, or "" if it throws none.
template <typename F>
std::string error_of(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace modalbench::testing
