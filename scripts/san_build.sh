# Sourced by fuzz.sh and sanitize.sh: configures build-san once (clang-14, ASan + UBSan, fuzzer
# instrumentation; tests on, benchmarks off). It is a unity build (CMake's, 8 files a unit): the
# instrumented templates of Eigen, Ceres and nlohmann::json compile once per unit instead of
# once per file (measured, clang-14 + ASan: the config library 90 s -> 55 s, deploy 37 s -> 33 s,
# sim 18 s -> 13 s).
# The Release build, the one that ships, compiles file by file.
SAN_BUILD=build-san
if [ ! -f "$SAN_BUILD/CMakeCache.txt" ] || ! grep -q "BIOTRACK_BUILD_TESTS:BOOL=ON" "$SAN_BUILD/CMakeCache.txt" ||
   ! grep -q "CMAKE_UNITY_BUILD:BOOL=ON" "$SAN_BUILD/CMakeCache.txt"; then
  cmake -S . -B "$SAN_BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++-14 \
        -DBIOTRACK_FUZZ=ON -DBIOTRACK_BUILD_TESTS=ON -DBIOTRACK_BUILD_BENCHMARKS=OFF \
        -DCMAKE_UNITY_BUILD:BOOL=ON > /dev/null
fi
