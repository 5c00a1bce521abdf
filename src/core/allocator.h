#pragma once

#include <string>

namespace tristereo {

// Makes glibc keep freed memory for reuse instead of handing every large block back to the
// kernel. Each forward pass allocates and frees hundreds of volume-sized tensors; by default each
// is a fresh mmap whose pages fault in one by one on first touch (most of an out-of-place
// element-wise op's time on the VMs we measured). Call once at start-up, before heavy work;
// the process's resident memory then stays near its peak.
void keep_freed_memory_for_reuse();

// The heap in transparent huge pages (2 MB: a 512th of the first-touch page faults, which are most
// of a single image's time for the classical matchers; docs/speed.md, "Huge pages"). glibc does
// it where GLIBC_TUNABLES holds glibc.malloc.hugetlb=1 as a process starts: the value the variable
// should have for that, given its value now (null: unset), or "" where it names
// glibc.malloc.hugetlb already (ours, or a user's choice: =0 turns it off).
std::string tunables_with_huge_pages(const char* current);

// Sets GLIBC_TUNABLES so (tunables_with_huge_pages); whether it changed, in which case this
// process has no huge pages yet and the processes it starts will.
bool ask_for_huge_pages();

}  // namespace tristereo
