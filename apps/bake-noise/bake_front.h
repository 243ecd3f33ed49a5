// The command-line front shared by bake-noise and bake-marble: options, one bake, output, report.
#pragma once

namespace parvo::bake_cli {

enum class Tool { noise, marble };

int main(Tool tool, int argc, char** argv);

}  // namespace parvo::bake_cli
