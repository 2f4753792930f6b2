#include "brute_force.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#ifdef _OPENMP
#include <omp.h>
#endif

namespace recal::detail {
namespace {

// Descriptor rows copied into zero-padded 64-bit words (AKAZE's 61 bytes, ORB's 32, ...): padding adds nothing to
// a XOR popcount.
struct PackedBits {
  std::vector<std::uint64_t> words;
  int words_per_row = 0;
  const std::uint64_t* row(int r) const { return words.data() + static_cast<std::size_t>(r) * words_per_row; }
};

PackedBits pack(const cv::Mat& rows) {
  PackedBits p;
  p.words_per_row = (rows.cols + 7) / 8;
  p.words.assign(static_cast<std::size_t>(rows.rows) * p.words_per_row, 0);
  for (int r = 0; r < rows.rows; ++r) std::memcpy(p.words.data() + static_cast<std::size_t>(r) * p.words_per_row, rows.ptr(r), rows.cols);
  return p;
}

using HammingRow = void (*)(const std::uint64_t* q, const PackedBits& train, float* out);

// Hamming distances of one packed query row to every train row. Inlined into both variants below, so the POPCNT
// one compiles __builtin_popcountll to the instruction.
__attribute__((always_inline)) inline void hamming_row(const std::uint64_t* q, const PackedBits& train, float* out) {
  const int n = static_cast<int>(train.words.size() / static_cast<std::size_t>(train.words_per_row));
  for (int t = 0; t < n; ++t) {
    const std::uint64_t* w = train.row(t);
    int d = 0;
    for (int k = 0; k < train.words_per_row; ++k) d += __builtin_popcountll(q[k] ^ w[k]);
    out[t] = static_cast<float>(d);
  }
}

void hamming_row_generic(const std::uint64_t* q, const PackedBits& train, float* out) { hamming_row(q, train, out); }

#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
// The build targets baseline x86-64 (no -march=native), where __builtin_popcountll is a bit-twiddling sequence
// several times slower than the POPCNT instruction; this variant is chosen at run time where the CPU has it.
__attribute__((target("popcnt"))) void hamming_row_popcnt(const std::uint64_t* q, const PackedBits& train, float* out) {
  hamming_row(q, train, out);
}

HammingRow pick_hamming() { return __builtin_cpu_supports("popcnt") ? hamming_row_popcnt : hamming_row_generic; }
#else
HammingRow pick_hamming() { return hamming_row_generic; }
#endif

void l2_row(const float* q, const cv::Mat& train, float* out) {
  const int dims = train.cols;
  for (int t = 0; t < train.rows; ++t) {
    const float* w = train.ptr<float>(t);
    float sum = 0;
    for (int k = 0; k < dims; ++k) {
      const float d = q[k] - w[k];
      sum += d * d;
    }
    out[t] = std::sqrt(sum);
  }
}

struct Best {
  float distance = std::numeric_limits<float>::infinity();
  int index = -1;
};

}  // namespace

void brute_force_nearest(const cv::Mat& query, const cv::Mat& train, bool binary, int num_threads,
                         std::vector<NearestTwo>& forward, std::vector<int>& backward_best) {
  const int nq = query.rows, nt = train.rows;
  forward.assign(static_cast<std::size_t>(nq), NearestTwo{});
  backward_best.assign(static_cast<std::size_t>(nt), -1);
  if (nq == 0 || nt == 0) return;
  PackedBits packed_query, packed_train;
  cv::Mat query_f, train_f;
  if (binary) {
    packed_query = pack(query);
    packed_train = pack(train);
  } else {
    query_f = query.isContinuous() ? query : query.clone();
    train_f = train.isContinuous() ? train : train.clone();
  }
  const HammingRow hamming = pick_hamming();
  const int threads = std::max(1, std::min(num_threads, nq));
  std::vector<std::vector<Best>> backward(static_cast<std::size_t>(threads), std::vector<Best>(static_cast<std::size_t>(nt)));
#pragma omp parallel num_threads(threads) if (threads > 1)
  {
    int thread = 0;
#ifdef _OPENMP
    thread = omp_get_thread_num();
#endif
    std::vector<Best>& mine = backward[static_cast<std::size_t>(thread)];
    std::vector<float> distances(static_cast<std::size_t>(nt));
#pragma omp for schedule(static)
    for (int q = 0; q < nq; ++q) {
      if (binary) {
        hamming(packed_query.row(q), packed_train, distances.data());
      } else {
        l2_row(query_f.ptr<float>(q), train_f, distances.data());
      }
      NearestTwo& f = forward[static_cast<std::size_t>(q)];
      for (int t = 0; t < nt; ++t) {
        const float d = distances[static_cast<std::size_t>(t)];
        if (d < f.best_distance) {
          f.second_distance = f.best_distance;
          f.best_distance = d;
          f.best = t;
        } else if (d < f.second_distance) {
          f.second_distance = d;
        }
        Best& b = mine[static_cast<std::size_t>(t)];
        if (d < b.distance) b = {d, q};  // q ascends within a thread: ties keep the lower query index
      }
    }
  }
  // Merge the threads' backward bests: the smaller distance, on a tie the lower query index.
  for (int t = 0; t < nt; ++t) {
    Best best;
    for (const std::vector<Best>& part : backward) {
      const Best& b = part[static_cast<std::size_t>(t)];
      if (b.index < 0) continue;
      if (b.distance < best.distance || (b.distance == best.distance && b.index < best.index)) best = b;
    }
    backward_best[static_cast<std::size_t>(t)] = best.index;
  }
}

}  // namespace recal::detail
