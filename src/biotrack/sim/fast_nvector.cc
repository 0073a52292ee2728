#include "biotrack/sim/fast_nvector.h"

#include <nvector/nvector_serial.h>

#include <cmath>

namespace biotrack {

namespace {
inline sunrealtype* Data(N_Vector v) { return NV_DATA_S(v); }
inline sunindextype Length(N_Vector v) { return NV_LENGTH_S(v); }

void FastLinearSum(sunrealtype a, N_Vector x, sunrealtype b, N_Vector y, N_Vector z) {
  const sunindextype n = Length(x);
  const sunrealtype* xd = Data(x);
  const sunrealtype* yd = Data(y);
  sunrealtype* zd = Data(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = a * xd[i] + b * yd[i];
}
int FastLinearCombination(int nvec, sunrealtype* c, N_Vector* X, N_Vector z) {
  const sunindextype n = Length(z);
  sunrealtype* zd = Data(z);
  sunrealtype* xs[32];
  if (nvec > 32) return -1;
  for (int k = 0; k < nvec; ++k) xs[k] = Data(X[k]);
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
    for (sunindextype i = 0; i < n; ++i) zd[i] = a[k] * xd[i] + yd[i];
  }
  return 0;
}
sunrealtype FastWSqrSumLocal(N_Vector x, N_Vector w) {
  const sunindextype n = Length(x);
  const sunrealtype* xd = Data(x);
  const sunrealtype* wd = Data(w);
  sunrealtype sum = 0;
  for (sunindextype i = 0; i < n; ++i) sum += (xd[i] * wd[i]) * (xd[i] * wd[i]);
  return sum;
}
sunrealtype FastWrmsNorm(N_Vector x, N_Vector w) {
  return std::sqrt(FastWSqrSumLocal(x, w) / static_cast<sunrealtype>(Length(x)));
}
void FastScale(sunrealtype c, N_Vector x, N_Vector z) {
  const sunindextype n = Length(x);
  const sunrealtype* xd = Data(x);
  sunrealtype* zd = Data(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = c * xd[i];
}
void FastAbs(N_Vector x, N_Vector z) {
  const sunindextype n = Length(x);
  const sunrealtype* xd = Data(x);
  sunrealtype* zd = Data(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = std::abs(xd[i]);
}
void FastInv(N_Vector x, N_Vector z) {
  const sunindextype n = Length(x);
  const sunrealtype* xd = Data(x);
  sunrealtype* zd = Data(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = 1.0 / xd[i];
}
void FastAddConst(N_Vector x, sunrealtype b, N_Vector z) {
  const sunindextype n = Length(x);
  const sunrealtype* xd = Data(x);
  sunrealtype* zd = Data(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] + b;
}
void FastProd(N_Vector x, N_Vector y, N_Vector z) {
  const sunindextype n = Length(x);
  const sunrealtype* xd = Data(x);
  const sunrealtype* yd = Data(y);
  sunrealtype* zd = Data(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = xd[i] * yd[i];
}
void FastConst(sunrealtype c, N_Vector z) {
  const sunindextype n = Length(z);
  sunrealtype* zd = Data(z);
  for (sunindextype i = 0; i < n; ++i) zd[i] = c;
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
      for (sunindextype e = 0; e < n; ++e) zd[e] = a[j] * xd[e] + yd[e];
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
    for (sunindextype e = 0; e < n; ++e) {
      sunrealtype acc = 0;
      for (int j = 0; j < nsum; ++j) acc += c[j] * xs[j][e];
      zd[e] = acc;
    }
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
