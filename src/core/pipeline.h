#pragma once

// Three stages on three threads — read, compute, write — with at most `depth` items waiting
// between two stages, so memory stays flat however the stages' speeds differ. Items are written
// in the order they were read: the stages only overlap. The first stage to throw stops the
// others at their next item, and run_pipeline rethrows its exception once all have stopped
// (a read blocked on its source ends that stage only when the source returns).

#include <cstddef>
#include <exception>
#include <functional>
#include <optional>
#include <thread>

#include "core/bounded_queue.h"

namespace tristereo {

template <class In, class Out>
struct PipelineStages {
  std::function<std::optional<In>()> read;  // the next item; nullopt at the source's end
  std::function<Out(In)> compute;
  std::function<void(Out)> write;
};

template <class In, class Out>
void run_pipeline(const PipelineStages<In, Out>& stages, size_t depth = 2) {
  BoundedQueue<In> read(depth);
  BoundedQueue<Out> computed(depth);
  std::exception_ptr read_error, compute_error, write_error;
  std::thread reader([&] {
    try {
      while (std::optional<In> item = stages.read()) {
        if (!read.push(std::move(*item))) break;
      }
    } catch (...) {
      read_error = std::current_exception();
    }
    read.close();
  });
  std::thread writer([&] {
    try {
      while (std::optional<Out> item = computed.pop()) stages.write(std::move(*item));
    } catch (...) {
      write_error = std::current_exception();
      computed.close();  // the other stages stop at their next item
      read.close();
    }
  });
  try {
    while (std::optional<In> item = read.pop()) {
      if (!computed.push(stages.compute(std::move(*item)))) break;
    }
  } catch (...) {
    compute_error = std::current_exception();
    read.close();
  }
  computed.close();
  writer.join();
  reader.join();
  for (const std::exception_ptr& e : {compute_error, read_error, write_error}) {
    if (e) std::rethrow_exception(e);
  }
}

}  // namespace tristereo
