// SPDX-License-Identifier: Apache-2.0
#include "reed_solomon.hpp"

#include <array>

extern "C" {
#include <fec.h>
}

namespace staracc::link {
namespace {

constexpr std::size_t kN = 255, kParity = 32;

// The check that a codeword is clean, which is what nearly every codeword of a good
// pass is: its 32 syndromes, r(beta^j) for the code's roots beta^j = alpha^(11 j),
// j = 112..143, over GF(2^8) of x^8 + x^7 + x^2 + x + 1 (CCSDS 131.0-B §4), evaluated
// by Horner's rule with one product table per root. libfec computes them too, before
// it corrects; doing it here first lets a clean codeword skip libfec's slower
// general path. Only a codeword with a non-zero syndrome goes to decode_rs_ccsds.
class Syndromes {
 public:
  Syndromes() {
    std::array<std::uint8_t, 255> alpha{};  // alpha^k in the conventional basis
    unsigned x = 1;
    for (std::size_t k = 0; k < 255; ++k) {
      alpha[k] = static_cast<std::uint8_t>(x);
      x <<= 1;
      if (x & 0x100u) x ^= 0x187u;
    }
    std::array<std::uint8_t, 256> log{};
    for (std::size_t k = 0; k < 255; ++k) log[alpha[k]] = static_cast<std::uint8_t>(k);
    for (std::size_t j = 0; j < kParity; ++j) {
      const std::size_t root = (11 * (112 + j)) % 255;
      for (unsigned v = 1; v < 256; ++v) times_root_[j][v] = alpha[(log[v] + root) % 255];
      times_root_[j][0] = 0;
    }
  }

  // Whether every syndrome of the dual-basis codeword `data` (len symbols) is zero.
  bool clean(const unsigned char* data, std::size_t len) const {
    std::array<std::uint8_t, kParity> s{};
    for (std::size_t i = 0; i < len; ++i) {
      const std::uint8_t d = Tal1tab[data[i]];  // dual basis to conventional
      for (std::size_t j = 0; j < kParity; ++j) s[j] = times_root_[j][s[j]] ^ d;
    }
    std::uint8_t any = 0;
    for (std::uint8_t v : s) any |= v;
    return any == 0;
  }

 private:
  std::array<std::array<std::uint8_t, 256>, kParity> times_root_{};
};

const Syndromes& syndromes() {
  static const Syndromes s;
  return s;
}

}  // namespace

RsResult rs_correct(std::uint8_t* codeblock, unsigned interleave, unsigned virtual_fill) {
  RsResult out;
  out.ok = true;
  const std::size_t len = kN - virtual_fill;  // symbols of one shortened codeword
  std::array<unsigned char, kN> cw{};
  for (unsigned i = 0; i < interleave; ++i) {
    for (std::size_t k = 0; k < len; ++k) cw[k] = codeblock[k * interleave + i];
    if (syndromes().clean(cw.data(), len)) continue;
    const int r = decode_rs_ccsds(cw.data(), nullptr, 0, static_cast<int>(virtual_fill));
    if (r < 0) {
      out.ok = false;
      ++out.bad_codewords;
      continue;
    }
    out.corrected += r;
    if (r > 0) {
      for (std::size_t k = 0; k < len; ++k) codeblock[k * interleave + i] = cw[k];
    }
  }
  return out;
}

void rs_encode(std::uint8_t* codeblock, unsigned interleave, unsigned virtual_fill) {
  const std::size_t data = kN - kParity - virtual_fill;
  std::array<unsigned char, kN> cw{};
  std::array<unsigned char, kParity> parity{};
  for (unsigned i = 0; i < interleave; ++i) {
    for (std::size_t k = 0; k < data; ++k) cw[k] = codeblock[k * interleave + i];
    encode_rs_ccsds(cw.data(), parity.data(), static_cast<int>(virtual_fill));
    for (std::size_t k = 0; k < kParity; ++k) codeblock[(data + k) * interleave + i] = parity[k];
  }
}

}  // namespace staracc::link
