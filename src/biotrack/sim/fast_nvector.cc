#include "biotrack/sim/internal/fast_nvector.h"

#include <nvector/nvector_serial.h>

#include <cmath>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#include <type_traits>

namespace biotrack {

namespace {
inline sunrealtype* Data(N_Vector v) { return NV_DATA_S(v); }
inline sunindextype Length(N_Vector v) { return NV_LENGTH_S(v); }

// Calls body(n) with n a compile-time constant for the project's two lengths (the nine-state
// loop, the five-state plant), so that those loops are fully unrolled without a remainder or
// alias-check prologue; any other length runs the same body with a run-time n.
template <typename Body>
inline void ForLength(sunindextype n, Body&& body) {
  switch (n) {
    case 9:
      body(std::integral_constant<sunindextype, 9>{});
      break;
    case 5:
      body(std::integral_constant<sunindextype, 5>{});
      break;
    default:
      body(n);
  }
}

// z = a x + b y for a fixed length, two elements at a time (SSE2, which every x86-64 has):
// each pair is read before it is written, so z may be x or y, and every element is the same
// a * x + b * y the scalar loop computes.
template <int N>
void LinearSumFixed(double a, const double* xd, double b, const double* yd, double* zd) {
#if defined(__SSE2__)
  const __m128d va = _mm_set1_pd(a), vb = _mm_set1_pd(b);
  int i = 0;
  for (; i + 2 <= N; i += 2)
    _mm_storeu_pd(zd + i, _mm_add_pd(_mm_mul_pd(va, _mm_loadu_pd(xd + i)),
                                     _mm_mul_pd(vb, _mm_loadu_pd(yd + i))));
  for (; i < N; ++i) zd[i] = a * xd[i] + b * yd[i];
#else
  for (int i = 0; i < N; ++i) zd[i] = a * xd[i] + b * yd[i];
#endif
}
void FastLinearSum(sunrealtype a, N_Vector x, sunrealtype b, N_Vector y, N_Vector z) {
  const sunindextype n = Length(x);
  const sunrealtype* xd = Data(x);
  const sunrealtype* yd = Data(y);
  sunrealtype* zd = Data(z);
  if (n == 9) return LinearSumFixed<9>(a, xd, b, yd, zd);
  if (n == 5) return LinearSumFixed<5>(a, xd, b, yd, zd);
  for (sunindextype i = 0; i < n; ++i) zd[i] = a * xd[i] + b * yd[i];
}
// z = sum_k c[k] X[k] for a fixed length: the sums in registers, each element summed in the
// order k = 0, 1, ... as in the general loop (so the result is the same to the bit), z written
// last (z may be one of the X[k]).
template <int N>
int LinearCombinationFixed(int nvec, const sunrealtype* c, sunrealtype* const* xs,
                           sunrealtype* zd) {
  sunrealtype acc[N] = {};
  for (int k = 0; k < nvec; ++k)
    for (int i = 0; i < N; ++i) acc[i] += c[k] * xs[k][i];
  for (int i = 0; i < N; ++i) zd[i] = acc[i];
  return 0;
}
int FastLinearCombination(int nvec, sunrealtype* c, N_Vector* X, N_Vector z) {
  const sunindextype n = Length(z);
  sunrealtype* zd = Data(z);
  sunrealtype* xs[32];
  if (nvec > 32) return -1;
  for (int k = 0; k < nvec; ++k) xs[k] = Data(X[k]);
  if (n == 9) return LinearCombinationFixed<9>(nvec, c, xs, zd);
  if (n == 5) return LinearCombinationFixed<5>(nvec, c, xs, zd);
  for (sunindextype i = 0; i < n; ++i) {
    sunrealtype acc = 0;
    for (int k = 0; k < nvec; ++k) acc += c[k] * xs[k][i];
    zd[i] = acc;
  }
  return 0;
}
int FastScaleAddMulti(int nvec, sunrealtype* a, N_Vector x, N_Vector* Y, N_Vector* Z) {
  const sunindextype n = Length(x);
  const sunrealtype* xd = Data(x);
  for (int k = 0; k < nvec; ++k) {
    const sunrealtype* yd = Data(Y[k]);
    sunrealtype* zd = Data(Z[k]);
    ForLength(n, [&](auto len) {
      for (sunindextype i = 0; i < len; ++i) zd[i] = a[k] * xd[i] + yd[i];
    });
  }
  return 0;
}
sunrealtype FastWSqrSumLocal(N_Vector x, N_Vector w) {
  const sunindextype n = Length(x);
  const sunrealtype* xd = Data(x);
  const sunrealtype* wd = Data(w);
  sunrealtype sum = 0;
  ForLength(n, [&](auto len) {
    for (sunindextype i = 0; i < len; ++i) sum += (xd[i] * wd[i]) * (xd[i] * wd[i]);
  });
  return sum;
}
sunrealtype FastWrmsNorm(N_Vector x, N_Vector w) {
  return std::sqrt(FastWSqrSumLocal(x, w) / static_cast<sunrealtype>(Length(x)));
}
void FastScale(sunrealtype c, N_Vector x, N_Vector z) {
  const sunindextype n = Length(x);
  const sunrealtype* xd = Data(x);
  sunrealtype* zd = Data(z);
  ForLength(n, [&](auto len) {
    for (sunindextype i = 0; i < len; ++i) zd[i] = c * xd[i];
  });
}
void FastAbs(N_Vector x, N_Vector z) {
  const sunindextype n = Length(x);
  const sunrealtype* xd = Data(x);
  sunrealtype* zd = Data(z);
  ForLength(n, [&](auto len) {
    for (sunindextype i = 0; i < len; ++i) zd[i] = std::abs(xd[i]);
  });
}
void FastInv(N_Vector x, N_Vector z) {
  const sunindextype n = Length(x);
  const sunrealtype* xd = Data(x);
  sunrealtype* zd = Data(z);
  ForLength(n, [&](auto len) {
    for (sunindextype i = 0; i < len; ++i) zd[i] = 1.0 / xd[i];
  });
}
void FastAddConst(N_Vector x, sunrealtype b, N_Vector z) {
  const sunindextype n = Length(x);
  const sunrealtype* xd = Data(x);
  sunrealtype* zd = Data(z);
  ForLength(n, [&](auto len) {
    for (sunindextype i = 0; i < len; ++i) zd[i] = xd[i] + b;
  });
}
void FastProd(N_Vector x, N_Vector y, N_Vector z) {
  const sunindextype n = Length(x);
  const sunrealtype* xd = Data(x);
  const sunrealtype* yd = Data(y);
  sunrealtype* zd = Data(z);
  ForLength(n, [&](auto len) {
    for (sunindextype i = 0; i < len; ++i) zd[i] = xd[i] * yd[i];
  });
}
void FastConst(sunrealtype c, N_Vector z) {
  const sunindextype n = Length(z);
  sunrealtype* zd = Data(z);
  ForLength(n, [&](auto len) {
    for (sunindextype i = 0; i < len; ++i) zd[i] = c;
  });
}

// The vector-array operations CVODES uses for forward sensitivities.
int FastLinearSumVectorArray(int nvec, sunrealtype a, N_Vector* X, sunrealtype b, N_Vector* Y,
                             N_Vector* Z) {
  for (int k = 0; k < nvec; ++k) FastLinearSum(a, X[k], b, Y[k], Z[k]);
  return 0;
}
int FastScaleVectorArray(int nvec, sunrealtype* c, N_Vector* X, N_Vector* Z) {
  for (int k = 0; k < nvec; ++k) FastScale(c[k], X[k], Z[k]);
  return 0;
}
int FastConstVectorArray(int nvec, sunrealtype c, N_Vector* Z) {
  for (int k = 0; k < nvec; ++k) FastConst(c, Z[k]);
  return 0;
}
int FastWrmsNormVectorArray(int nvec, N_Vector* X, N_Vector* W, sunrealtype* nrm) {
  for (int k = 0; k < nvec; ++k) nrm[k] = FastWrmsNorm(X[k], W[k]);
  return 0;
}
// Z[j][i] = a[j] X[i] + Y[j][i] for i < nvec, j < nsum.
int FastScaleAddMultiVectorArray(int nvec, int nsum, sunrealtype* a, N_Vector* X, N_Vector** Y,
                                 N_Vector** Z) {
  for (int i = 0; i < nvec; ++i) {
    const sunindextype n = Length(X[i]);
    const sunrealtype* xd = Data(X[i]);
    for (int j = 0; j < nsum; ++j) {
      const sunrealtype* yd = Data(Y[j][i]);
      sunrealtype* zd = Data(Z[j][i]);
      ForLength(n, [&](auto len) {
        for (sunindextype e = 0; e < len; ++e) zd[e] = a[j] * xd[e] + yd[e];
      });
    }
  }
  return 0;
}
// Z[i] = sum_j c[j] X[j][i] for i < nvec.
int FastLinearCombinationVectorArray(int nvec, int nsum, sunrealtype* c, N_Vector** X,
                                     N_Vector* Z) {
  if (nsum > 32) return -1;
  sunrealtype* xs[32];
  for (int i = 0; i < nvec; ++i) {
    for (int j = 0; j < nsum; ++j) xs[j] = Data(X[j][i]);
    const sunindextype n = Length(Z[i]);
    sunrealtype* zd = Data(Z[i]);
    ForLength(n, [&](auto len) {
      for (sunindextype e = 0; e < len; ++e) {
        sunrealtype acc = 0;
        for (int j = 0; j < nsum; ++j) acc += c[j] * xs[j][e];
        zd[e] = acc;
      }
    });
  }
  return 0;
}

}  // namespace

void InstallFastVectorOps(N_Vector v) {
  v->ops->nvlinearsum = FastLinearSum;
  v->ops->nvlinearcombination = FastLinearCombination;
  v->ops->nvscaleaddmulti = FastScaleAddMulti;
  v->ops->nvwsqrsumlocal = FastWSqrSumLocal;
  v->ops->nvwrmsnorm = FastWrmsNorm;
  v->ops->nvscale = FastScale;
  v->ops->nvabs = FastAbs;
  v->ops->nvinv = FastInv;
  v->ops->nvaddconst = FastAddConst;
  v->ops->nvprod = FastProd;
  v->ops->nvconst = FastConst;
  v->ops->nvlinearsumvectorarray = FastLinearSumVectorArray;
  v->ops->nvscalevectorarray = FastScaleVectorArray;
  v->ops->nvconstvectorarray = FastConstVectorArray;
  v->ops->nvwrmsnormvectorarray = FastWrmsNormVectorArray;
  v->ops->nvscaleaddmultivectorarray = FastScaleAddMultiVectorArray;
  v->ops->nvlinearcombinationvectorarray = FastLinearCombinationVectorArray;
}

}  // namespace biotrack
