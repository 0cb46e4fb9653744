// The DDS domain of a unit test: its fixed default (each binary or test has
// its own) shifted by $STANCE_TEST_DOMAIN_BASE - 40, as tests/integration/lib.sh
// shifts the integration tests' domains, so that two checkouts can run the
// DDS tests at the same time without seeing each other. Unset or empty: the
// default, unchanged. A value that is not an integer, or a domain outside
// Fast DDS's 0..232, aborts the binary with a message (a test silently on the
// wrong domain would be worse).
#pragma once

#include <cstdio>
#include <cstdlib>

namespace stance::testing {

inline int TestDomain(int default_domain) {
  const char* v = std::getenv("STANCE_TEST_DOMAIN_BASE");
  if (v == nullptr || *v == '\0') return default_domain;
  char* end = nullptr;
  const long base = std::strtol(v, &end, 10);
  const long domain = default_domain + base - 40;
  if (*end != '\0' || domain < 0 || domain > 232) {
    std::fprintf(stderr,
                 "STANCE_TEST_DOMAIN_BASE=%s: not an integer, or it puts domain %d at %ld "
                 "(outside 0..232)\n",
                 v, default_domain, domain);
    std::abort();
  }
  return static_cast<int>(domain);
}

}  // namespace stance::testing
