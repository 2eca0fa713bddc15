// SPDX-License-Identifier: Apache-2.0 WITH LLVM-exception
// libFuzzer target: the DXF reader with its side file. The input is the drawing,
// then optionally a NUL byte and the side file's JSON (tests/fuzz/dxf_seeds are made
// so; an empty one: the naming rule of the layer names); without a NUL, the side file
// maps layer "0" to region 1. Any input is either read or rejected with an
// afd::Error; a domain that is read is validated as the mesher would (Mesher's
// constructor), which must not crash either.
#include <afd/io/read_dxf.h>
#include <afd/mesher.h>

#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t *data, std::size_t size)
{
  const std::string input(reinterpret_cast<const char *>(data), size);
  const auto        nul  = input.find('\0');
  const std::string dxf  = input.substr(0, nul);
  const std::string side = nul == std::string::npos ? R"({"layers": {"0": {"kind": "region", "region": 1}}})"
                                                    : input.substr(nul + 1);
  try
    {
      const afd::InputModel model = afd::read_dxf_string(dxf, side, "fuzz.dxf", "fuzz.dxf.json");
      if (model.domain.segments.size() < 200)
        {
          const afd::Mesher mesher(model.domain, model.mesh_options);
          (void)mesher;
        }
    }
  catch (const afd::Error &)
    {
    }
  return 0;
}
