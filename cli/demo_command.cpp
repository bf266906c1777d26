#include "commands.hpp"

#include <cstdio>

namespace veritas::cli {

int demo_command(const Args&) {
  std::printf("demo: not written yet\n");
  return 0;
}

}  // namespace veritas::cli
