#pragma once

namespace tristereo {

// Makes glibc keep freed memory for reuse instead of handing every large block back to the
// kernel. Each forward pass allocates and frees hundreds of volume-sized tensors; by default each
// is a fresh mmap whose pages fault in one by one on first touch (most of an out-of-place
// element-wise op's time on the VMs we measured). Call once at start-up, before heavy work;
// the process's resident memory then stays near its peak.
void keep_freed_memory_for_reuse();

}  // namespace tristereo
