// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// libFuzzer target: Triangle's .poly reader (it reads files, so the input goes through
// a temporary file).
#include <afd/io/io.h>

#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
  const std::string path = afd::fuzz::write_temp(data, size, ".poly");
  try
    {
      afd::InputModel model = afd::read_poly(path);
      (void)model;
    }
  catch (const afd::Error &)
    {
    }
  return 0;
}
