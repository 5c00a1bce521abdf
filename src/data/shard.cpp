#include "data/shard.h"

#include <fmt/format.h>

#include <algorithm>
#include <regex>

#include "core/error.h"

namespace tristereo {

Shard parse_shard(const std::string& text) {
  static const std::regex form(R"(([1-9]\d{0,6})/([1-9]\d{0,6}))");
  std::smatch m;
  if (std::regex_match(text, m, form)) {
    const Shard s{std::stoll(m[1]), std::stoll(m[2])};
    if (s.index <= s.count && s.count <= 1000000) return s;
  }
  throw Error(fmt::format(
      "--shard '{}': expected K/N, the K-th of N parts (1 <= K <= N <= 1000000, e.g. 3/8)", text));
}

DatasetPart::DatasetPart(const Dataset& whole, size_t begin, size_t end)
    : whole_(whole), begin_(begin), end_(end) {
  if (begin > end || end > whole.size()) {
    throw Error(fmt::format("samples [{}, {}) of a dataset of {}", begin, end, whole.size()));
  }
}

std::pair<size_t, size_t> shard_range(size_t n, Shard s) {
  // floor(k n / N) without overflow: n = q N + r.
  const auto count = static_cast<size_t>(s.count);
  const auto edge = [&](int64_t k) {
    const auto kk = static_cast<size_t>(k);
    return kk * (n / count) + kk * (n % count) / count;
  };
  return {edge(s.index - 1), edge(s.index)};
}

DatasetPart shard_of(const Dataset& whole, Shard s, size_t limit) {
  const size_t n = limit > 0 ? std::min(limit, whole.size()) : whole.size();
  const auto [begin, end] = shard_range(n, s);
  return DatasetPart(whole, begin, end);
}

}  // namespace tristereo
