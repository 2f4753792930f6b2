#include "brute_force.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#if defined(__GNUC__) && defined(__x86_64__)
#include <immintrin.h>
#endif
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

#if defined(__GNUC__) && defined(__x86_64__)
#define RECAL_HAVE_AVX512_HAMMING 1
// The train rows stored word-major for the AVX-512 kernel: word k of every row contiguous, rows padded to a multiple
// of eight with zeros (their distances are masked to "infinite").
struct WordMajorBits {
  std::vector<std::uint64_t> words;
  int words_per_row = 0, rows = 0, padded_rows = 0;
  const std::uint64_t* word(int k) const { return words.data() + static_cast<std::size_t>(k) * padded_rows; }
};

WordMajorBits pack_word_major(const PackedBits& rows) {
  WordMajorBits w;
  w.words_per_row = rows.words_per_row;
  w.rows = static_cast<int>(rows.words.size() / static_cast<std::size_t>(rows.words_per_row));
  w.padded_rows = (w.rows + 7) / 8 * 8;
  w.words.assign(static_cast<std::size_t>(w.words_per_row) * w.padded_rows, 0);
  for (int r = 0; r < w.rows; ++r) {
    for (int k = 0; k < w.words_per_row; ++k) w.words[static_cast<std::size_t>(k) * w.padded_rows + r] = rows.row(r)[k];
  }
  return w;
}

// GCC 12's AVX-512 min/max intrinsics start from _mm512_undefined_epi32() and warn about it (GCC bug 105593).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
// kQueries query rows first, first + 1, ... against every train row, eight train rows per step (XOR with the
// broadcast query word, VPOPCNTQ, add): each query's best and second-best train row, and the train rows' best
// query. Each train word is loaded once for all the queries, and the queries' distances are merged lane by lane
// before the one compare with the stored best (strictly smaller wins, and the lower query comes first on a tie, so
// ties keep the lower query index as in the portable loop). Per lane and query it keeps the two smallest distances
// and the first index of the smallest; the lanes are merged at the end.
template <int kQueries>
__attribute__((target("avx512f,avx512vpopcntdq"))) void nearest_avx512(const PackedBits& queries, int first,
                                                                      const WordMajorBits& train, NearestTwo* forward,
                                                                      std::int64_t* backward_distance,
                                                                      std::int64_t* backward_query) {
  const __m512i infinite = _mm512_set1_epi64(std::numeric_limits<std::int64_t>::max());
  const __m512i lane = _mm512_set_epi64(7, 6, 5, 4, 3, 2, 1, 0);
  __m512i best[kQueries], second[kQueries], best_index[kQueries];
  const std::uint64_t* q[kQueries];
  for (int j = 0; j < kQueries; ++j) {
    best[j] = second[j] = infinite;
    best_index[j] = _mm512_set1_epi64(-1);
    q[j] = queries.row(first + j);
  }
  for (int t = 0; t < train.padded_rows; t += 8) {
    __m512i d[kQueries];
    for (int j = 0; j < kQueries; ++j) d[j] = _mm512_setzero_si512();
    for (int k = 0; k < train.words_per_row; ++k) {
      const __m512i w = _mm512_loadu_si512(train.word(k) + t);
      for (int j = 0; j < kQueries; ++j) {
        const __m512i x = _mm512_xor_si512(w, _mm512_set1_epi64(static_cast<long long>(q[j][k])));
        d[j] = _mm512_add_epi64(d[j], _mm512_popcnt_epi64(x));
      }
    }
    const int left = train.rows - t;
    const __m512i row_index = _mm512_add_epi64(lane, _mm512_set1_epi64(t));
    __m512i nearest = infinite, nearest_query = _mm512_setzero_si512();
    for (int j = 0; j < kQueries; ++j) {
      if (left < 8) d[j] = _mm512_mask_mov_epi64(infinite, static_cast<__mmask8>((1u << left) - 1), d[j]);
      const __mmask8 closer = _mm512_cmplt_epi64_mask(d[j], best[j]);
      second[j] = _mm512_min_epi64(second[j], _mm512_max_epi64(best[j], d[j]));
      best[j] = _mm512_min_epi64(best[j], d[j]);
      best_index[j] = _mm512_mask_mov_epi64(best_index[j], closer, row_index);
      const __mmask8 nearer = _mm512_cmplt_epi64_mask(d[j], nearest);
      nearest = _mm512_mask_mov_epi64(nearest, nearer, d[j]);
      nearest_query = _mm512_mask_mov_epi64(nearest_query, nearer, _mm512_set1_epi64(first + j));
    }
    const __m512i previous = _mm512_loadu_si512(backward_distance + t);
    const __mmask8 improves = _mm512_cmplt_epi64_mask(nearest, previous);
    _mm512_mask_storeu_epi64(backward_distance + t, improves, nearest);
    _mm512_mask_storeu_epi64(backward_query + t, improves, nearest_query);
  }
  for (int j = 0; j < kQueries; ++j) {
    alignas(64) std::int64_t b[8], s[8], i[8];
    _mm512_store_si512(b, best[j]);
    _mm512_store_si512(s, second[j]);
    _mm512_store_si512(i, best_index[j]);
    int winner = 0;  // lane 0 always holds a real row (train row 0)
    for (int l = 1; l < 8; ++l) {
      if (b[l] < b[winner] || (b[l] == b[winner] && i[l] >= 0 && i[l] < i[winner])) winner = l;
    }
    std::int64_t runner_up = s[winner];
    for (int l = 0; l < 8; ++l) {
      if (l != winner) runner_up = std::min(runner_up, b[l]);
    }
    const std::int64_t none = std::numeric_limits<std::int64_t>::max();
    NearestTwo& f = forward[first + j];
    f.best = static_cast<int>(i[winner]);
    f.best_distance = b[winner] == none ? std::numeric_limits<float>::infinity() : static_cast<float>(b[winner]);
    f.second_distance = runner_up == none ? std::numeric_limits<float>::infinity() : static_cast<float>(runner_up);
  }
}

#pragma GCC diagnostic pop

bool use_avx512() {
  // RECAL_PORTABLE_MATCHING=1 forces the portable loop (tests compare the two).
  const char* portable = std::getenv("RECAL_PORTABLE_MATCHING");
  if (portable != nullptr && std::string(portable) == "1") return false;
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vpopcntdq");
}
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

// Merges the threads' backward bests: the smaller distance, on a tie the lower query index.
void merge_backward(const std::vector<std::vector<Best>>& backward, std::vector<int>& backward_best) {
  for (std::size_t t = 0; t < backward_best.size(); ++t) {
    Best best;
    for (const std::vector<Best>& part : backward) {
      const Best& b = part[t];
      if (b.index < 0) continue;
      if (b.distance < best.distance || (b.distance == best.distance && b.index < best.index)) best = b;
    }
    backward_best[t] = best.index;
  }
}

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
  const int threads = std::max(1, std::min(num_threads, nq));
  std::vector<std::vector<Best>> backward(static_cast<std::size_t>(threads),
                                          std::vector<Best>(static_cast<std::size_t>(nt)));
#ifdef RECAL_HAVE_AVX512_HAMMING
  if (binary && use_avx512()) {
    const WordMajorBits word_major = pack_word_major(packed_train);
#pragma omp parallel num_threads(threads) if (threads > 1)
    {
      int thread = 0;
#ifdef _OPENMP
      thread = omp_get_thread_num();
#endif
      std::vector<std::int64_t> distance(static_cast<std::size_t>(word_major.padded_rows),
                                         std::numeric_limits<std::int64_t>::max());
      std::vector<std::int64_t> best_query(distance.size(), -1);
      // Four queries per pass over the train rows, the last few one at a time.
      constexpr int kBlock = 4;
      const int blocks = nq / kBlock;
#pragma omp for schedule(static)
      for (int block = 0; block < blocks; ++block) {
        nearest_avx512<kBlock>(packed_query, block * kBlock, word_major, forward.data(), distance.data(),
                               best_query.data());
      }
#pragma omp for schedule(static)
      for (int q = blocks * kBlock; q < nq; ++q) {
        nearest_avx512<1>(packed_query, q, word_major, forward.data(), distance.data(), best_query.data());
      }
      std::vector<Best>& mine = backward[static_cast<std::size_t>(thread)];
      for (int t = 0; t < nt; ++t) {
        if (best_query[static_cast<std::size_t>(t)] < 0) continue;
        mine[static_cast<std::size_t>(t)] = {static_cast<float>(distance[static_cast<std::size_t>(t)]),
                                             static_cast<int>(best_query[static_cast<std::size_t>(t)])};
      }
    }
    merge_backward(backward, backward_best);
    return;
  }
#endif
  const HammingRow hamming = pick_hamming();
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
  merge_backward(backward, backward_best);
}

}  // namespace recal::detail
