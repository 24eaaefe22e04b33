#include "scenecheck/perception/pddl_name.h"

#include <algorithm>
#include <cctype>

namespace scenecheck::perception {

bool IsPddlName(const std::string& s) {
  if (s.empty() || !std::isalpha(static_cast<unsigned char>(s[0]))) return false;
  return std::all_of(s.begin(), s.end(), [](char ch) {
    return std::isalnum(static_cast<unsigned char>(ch)) || ch == '-' || ch == '_';
  });
}

}  // namespace scenecheck::perception
