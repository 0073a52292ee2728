// libFuzzer target: any bytes as a CSV log / reference table.
#include <cstddef>
#include <cstdint>
#include <string>

#include "biotrack/core/error.h"
#include "biotrack/io/csv.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const biotrack::CsvTable t = biotrack::ParseCsv(text, "fuzz.csv", {"t"});
    (void)biotrack::UniformStep(t, t.Column("t", "fuzz.csv"), "fuzz.csv");
  } catch (const biotrack::InputError&) {
  }
  return 0;
}
