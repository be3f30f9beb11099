// SPDX-License-Identifier: BSD-3-Clause
// SPDX-FileCopyrightText: 2026 The sarrt authors
// sarrt_host/text.hpp: checks and escapes for untrusted text in the host
// tools' inputs and messages (docs/cli.md). Header-only.
#pragma once
#include <cctype>
#include <cstdio>
#include <string>

namespace sarrt_host {

/// A number written in plain decimal: optional sign, digits with an optional
/// fraction, optional exponent; no hex, no octal-looking leading zeros, no
/// nan/inf, no blanks. Leading zeros ("007") only if allowed: CLI11
/// would read them as octal, strtod (CSV) as decimal.
inline bool plain_decimal(const std::string& s, bool allow_leading_zeros = false) {
  std::size_t k = 0;
  const std::size_t n = s.size();
  if (k < n && (s[k] == '+' || s[k] == '-')) ++k;
  const std::size_t int_start = k;
  while (k < n && std::isdigit(static_cast<unsigned char>(s[k]))) ++k;
  const std::size_t int_digits = k - int_start;
  if (!allow_leading_zeros && int_digits > 1 && s[int_start] == '0') return false;  // 010 would be octal to CLI11
  std::size_t frac_digits = 0;
  if (k < n && s[k] == '.') {
    ++k;
    const std::size_t f = k;
    while (k < n && std::isdigit(static_cast<unsigned char>(s[k]))) ++k;
    frac_digits = k - f;
  }
  if (int_digits + frac_digits == 0) return false;
  if (k < n && (s[k] == 'e' || s[k] == 'E')) {
    ++k;
    if (k < n && (s[k] == '+' || s[k] == '-')) ++k;
    const std::size_t e = k;
    while (k < n && std::isdigit(static_cast<unsigned char>(s[k]))) ++k;
    if (k == e) return false;
  }
  return k == n;
}

/// Untrusted text (a file's header, a field) made safe for a message:
/// bytes outside printable ASCII become \xNN, and the result is cut at
/// `max_chars` with "...".
inline std::string printable(const std::string& s, std::size_t max_chars = 60) {
  std::string out;
  for (unsigned char ch : s) {
    if (out.size() >= max_chars) {
      out += "...";
      break;
    }
    if (ch >= 0x20 && ch < 0x7f) {
      out += static_cast<char>(ch);
    } else {
      char b[8];
      std::snprintf(b, sizeof b, "\\x%02X", ch);
      out += b;
    }
  }
  return out;
}

}  // namespace sarrt_host
