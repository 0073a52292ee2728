# Sourced by fuzz.sh and sanitize.sh: configures build-san once (clang-14, ASan + UBSan, fuzzer
# instrumentation; tests on, benchmarks off).
SAN_BUILD=build-san
if [ ! -f "$SAN_BUILD/CMakeCache.txt" ] || ! grep -q "BIOTRACK_BUILD_TESTS:BOOL=ON" "$SAN_BUILD/CMakeCache.txt"; then
  cmake -S . -B "$SAN_BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++-14 \
        -DBIOTRACK_FUZZ=ON -DBIOTRACK_BUILD_TESTS=ON -DBIOTRACK_BUILD_BENCHMARKS=OFF > /dev/null
fi
