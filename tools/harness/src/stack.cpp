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

}  // namespace

void SetProcessStack(StackFactory factory) {
  const std::lock_guard<std::mutex> lock(ProcessStackMutex());
  ProcessStackFactory() = factory ? std::move(factory) : PaperStackFactory();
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
