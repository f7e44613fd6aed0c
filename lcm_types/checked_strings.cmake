# cmake -DIN=<lcm-gen C++ header> -DOUT=<header> -P checked_strings.cmake
#
# lcm-gen 1.5.3's C++ decoder reads a string's int32 length field L (which counts the NUL)
# and checks only L > remaining bytes; it then computes L - 1, which overflows for INT_MIN
# (undefined behaviour, found by fuzz_lcm_obs), and assigns L - 1 characters as a size_t,
# which throws std::length_error for L <= 0 (a bare decode() of one such datagram ends the
# program). Every valid encoding has L >= 1, so the check made here refuses L <= 0 as
# undecodable (-1), before either happens. The pattern is the generator's fixed output: a
# header in which it is not found is copied as it is (a type without strings).
file(READ "${IN}" text)
string(REGEX REPLACE
  "if\\(__([A-Za-z0-9_]+)_len__ > maxlen - pos\\) return -1;"
  "if(__\\1_len__ > maxlen - pos || __\\1_len__ <= 0) return -1;"
  text "${text}")
file(WRITE "${OUT}" "${text}")
