// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// libFuzzer target: the JSON input reader. Any input is either read or rejected with
// an afd::Error.
#include <afd/io/io.h>

#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
  const std::string text(reinterpret_cast<const char *>(data), size);
  try
    {
      afd::InputModel model = afd::read_json_string(text, "fuzz.json");
      (void)model;
    }
  catch (const afd::Error &)
    {
    }
  return 0;
}
