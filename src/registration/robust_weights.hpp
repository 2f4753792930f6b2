#pragma once
// The robust kernels' IRLS weights w = rho'(r) / r (internal), one template per kernel over the number type, so the
// scalar kernels (robust_kernel.cpp) and the vectorised residual kernels (point_to_plane_kernel.cpp, eight double
// lanes at a time) use the same formula; rho and the references are in robust_kernel.hpp. A vectorised caller
// forms u = |r| x (1 / c), one multiplication instead of a division per lane. Written with selects (a ? b : c), which GCC applies lane by lane
// to vector types; V is double or a GCC vector of doubles. Always inlined: a vector never crosses a call.

#include "recal/registration/robust_kernel.hpp"

namespace recal::detail {

// Every kernel's weight is a function of the normalised residual u = |r| / c alone.
template <class V>
inline __attribute__((always_inline)) V huber_weight(V u) {
  return u <= 1.0 ? V{} + 1.0 : 1.0 / u;
}

template <class V>
inline __attribute__((always_inline)) V cauchy_weight(V u) {
  return 1.0 / (1.0 + u * u);
}

template <class V>
inline __attribute__((always_inline)) V tukey_weight(V u) {
  const V v = 1.0 - u * u;
  return u >= 1.0 ? V{} : v * v;
}

template <class V>
inline __attribute__((always_inline)) V geman_mcclure_weight(V u) {
  const V d = 1.0 + u * u;
  return 1.0 / (d * d);
}

/// Which formula a kernel object uses, for kernels that pick it at compile time. kOther: a kernel defined outside
/// recal, reachable only through its virtual weights().
enum class KernelKind { kNone, kHuber, kCauchy, kTukey, kGemanMcClure, kOther };

inline KernelKind kind_of(const RobustKernel* kernel) {
  if (kernel == nullptr) return KernelKind::kNone;
  if (dynamic_cast<const HuberKernel*>(kernel) != nullptr) return KernelKind::kHuber;
  if (dynamic_cast<const CauchyKernel*>(kernel) != nullptr) return KernelKind::kCauchy;
  if (dynamic_cast<const TukeyKernel*>(kernel) != nullptr) return KernelKind::kTukey;
  if (dynamic_cast<const GemanMcClureKernel*>(kernel) != nullptr) return KernelKind::kGemanMcClure;
  return KernelKind::kOther;
}

/// w(u) of kernel `kKind` (not kNone or kOther), u = |r| / c.
template <KernelKind kKind, class V>
inline __attribute__((always_inline)) V kernel_weight(V u) {
  if constexpr (kKind == KernelKind::kHuber) return huber_weight(u);
  if constexpr (kKind == KernelKind::kCauchy) return cauchy_weight(u);
  if constexpr (kKind == KernelKind::kTukey) return tukey_weight(u);
  if constexpr (kKind == KernelKind::kGemanMcClure) return geman_mcclure_weight(u);
  static_assert(kKind != KernelKind::kNone && kKind != KernelKind::kOther, "no formula for this kind");
}

}  // namespace recal::detail
