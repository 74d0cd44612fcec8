#pragma once

#include <string>
#include <string_view>
#include <vector>

extern char** environ;

namespace trimo {

// This process's environment with `name` set to `value` (any value it had
// dropped), for a child process: a secret passed this way is not on its
// command line, which every user can read.
inline std::vector<std::string> EnvironmentWith(const std::string& name,
                                                const std::string& value) {
  const std::string prefix = name + "=";
  std::vector<std::string> env = {prefix + value};
  for (char** e = environ; *e; ++e)
    if (std::string_view(*e).rfind(prefix, 0) != 0) env.emplace_back(*e);
  return env;
}

// Pointers to `strings`, null-terminated, as execve and posix_spawn take
// argv and envp; valid while `strings` is unchanged.
inline std::vector<char*> ExecArray(std::vector<std::string>& strings) {
  std::vector<char*> out;
  out.reserve(strings.size() + 1);
  for (std::string& s : strings) out.push_back(s.data());
  out.push_back(nullptr);
  return out;
}

}  // namespace trimo
