// The Catch2 runner. Catch returns the number of failed assertions; here also a test spec (a
// name, a tag) that matches no case fails (exit 2): ctest's entry for a case that does not
// exist, or a name catch_discover_tests cut in two at a ';', never passes.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

int main(int argc, char* argv[]) {
    Catch::Session session;
    if (const int bad = session.applyCommandLine(argc, argv)) return bad;
    auto& warnings = session.configData().warnings;
    warnings = Catch::WarnAbout::What(warnings | Catch::WarnAbout::NoTests);
    return session.run();
}
