#include <gtest/gtest.h>
#include <torch/torch.h>

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  at::set_num_threads(2);  // LibTorch starts with one thread here
  return RUN_ALL_TESTS();
}
