// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// libFuzzer target: the density-point reader (lines "x y h [w]").
#include <afd/io/io.h>

#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
  const std::string path = afd::fuzz::write_temp(data, size, ".density");
  try
    {
      const std::vector<afd::DensityPoint> points = afd::read_density(path);
      (void)points;
    }
  catch (const afd::Error &)
    {
    }
  return 0;
}
