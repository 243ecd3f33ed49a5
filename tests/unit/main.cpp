// The Catch2 runner. Catch returns the number of failed assertions; here also
// - a test spec (a name, a tag) that matches no case fails (exit 2): ctest's entry for a case
//   that does not exist, or a name catch_discover_tests cut in two at a ';', never passes;
// - a run with no failure in which a case was skipped (test::corpus_path found no corpus) exits
//   test::kSkipExit, which ctest reports as Skipped for the [corpus] cases; exactly kSkipExit
//   failed assertions exit one more, still a failure.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include "test_util.h"

int main(int argc, char* argv[]) {
    Catch::Session session;
    if (const int bad = session.applyCommandLine(argc, argv)) return bad;
    auto& warnings = session.configData().warnings;
    warnings = Catch::WarnAbout::What(warnings | Catch::WarnAbout::NoTests);
    const int failed = session.run();
    if (failed != 0) return failed == parvo::test::kSkipExit ? failed + 1 : failed;
    return parvo::test::skipped_cases() > 0 ? parvo::test::kSkipExit : 0;
}
