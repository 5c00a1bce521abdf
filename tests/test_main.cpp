#include <gtest/gtest.h>
#include <torch/torch.h>

#include "core/allocator.h"
#include "core/threads.h"

int main(int argc, char** argv) {
  tristereo::keep_freed_memory_for_reuse();  // as the tool runs
  ::testing::InitGoogleTest(&argc, argv);
  at::set_num_threads(2);  // LibTorch starts with one thread here
  tristereo::set_tool_threads(2);
  return RUN_ALL_TESTS();
}
