#include "scenecheck/harness/stack.h"

#include <mutex>
#include <utility>

namespace scenecheck::harness {
namespace {

std::mutex& ProcessStackMutex() {
  static std::mutex m;
  return m;
}

StackFactory& ProcessStackFactory() {
  static StackFactory factory = PaperStackFactory();
  return factory;
}

std::string& ProcessStackNameRef() {
  static std::string name = "paper";
  return name;
}

}  // namespace

void SetProcessStack(StackFactory factory, std::string name) {
  const std::lock_guard<std::mutex> lock(ProcessStackMutex());
  ProcessStackNameRef() = factory ? std::move(name) : "paper";
  ProcessStackFactory() = factory ? std::move(factory) : PaperStackFactory();
}

std::string ProcessStackName() {
  const std::lock_guard<std::mutex> lock(ProcessStackMutex());
  return ProcessStackNameRef();
}

std::unique_ptr<Stack> MakeProcessStack(const StackContext& context) {
  StackFactory factory;
  {
    const std::lock_guard<std::mutex> lock(ProcessStackMutex());
    factory = ProcessStackFactory();
  }
  return factory(context);
}

}  // namespace scenecheck::harness
