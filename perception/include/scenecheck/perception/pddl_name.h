#pragma once
// PDDL names, which the KB's export writes and scene files must therefore use: a letter,
// then letters, digits, '-' or '_'. Shared by sim (scenes are checked at load) and kb.

#include <string>

namespace scenecheck::perception {

bool IsPddlName(const std::string& s);

}  // namespace scenecheck::perception
