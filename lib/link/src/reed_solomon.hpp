// SPDX-License-Identifier: Apache-2.0
#pragma once
// Reed-Solomon (255,223) of CCSDS 131.0-B over a codeblock: I codewords interleaved
// symbol by symbol, each shortened by a virtual fill of q leading zero symbols, the
// 32 I check symbols after the frame, symbols in the dual basis. The codec is libfec's
// (Phil Karn's decode_rs_ccsds / encode_rs_ccsds, Debian's libfec-dev), not ours.

#include <cstddef>
#include <cstdint>

namespace staracc::link {

struct RsResult {
  bool ok = false;    // every codeword corrected (or clean)
  int corrected = 0;  // symbols corrected over the codeblock
  int bad_codewords = 0;
};

// Corrects `codeblock` ((255 - q) I bytes) in place.
RsResult rs_correct(std::uint8_t* codeblock, unsigned interleave, unsigned virtual_fill);

// Writes the check symbols of the frame at the start of `codeblock` after it.
void rs_encode(std::uint8_t* codeblock, unsigned interleave, unsigned virtual_fill);

}  // namespace staracc::link
