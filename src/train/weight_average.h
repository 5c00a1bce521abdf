#pragma once

#include <torch/torch.h>

#include <vector>

#include "model/tristereo_net.h"

namespace tristereo {

// An exponential moving average of a network's parameters (Polyak averaging). Batch-1 Adam at a
// rate that still learns makes the weights wander about a minimum (run 8's validation EPE swung
// between 2.0 and 3.1 px from one check to the next); their average sits nearer its centre.
// Buffers (batch-norm running statistics) are not averaged: they stay the trained ones.
class WeightAverage {
 public:
  // Starts from the network's current parameters; `decay` in (0, 1).
  WeightAverage(TriStereoNetImpl& net, double decay);

  // average = decay * average + (1 - decay) * parameters; after every optimizer step.
  void update();
  // Exchanges the averaged and the trained parameters (the network holds the other set after).
  void swap();
  // Makes the network's current parameters the average (a checkpoint's averaged weights).
  void reset();

  double decay() const { return decay_; }

  // While alive, the network holds the averaged parameters; the trained ones come back after.
  class Scope {
   public:
    explicit Scope(WeightAverage* average) : average_(average) {
      if (average_) average_->swap();
    }
    ~Scope() {
      if (average_) average_->swap();
    }
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;

   private:
    WeightAverage* average_;
  };

 private:
  std::vector<torch::Tensor> params_, average_;
  double decay_;
};

}  // namespace tristereo
