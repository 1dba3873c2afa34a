// Benchmark of the whole `dobshape design` process on the paper's spec:
// posix_spawn of the built binary, stdout to /dev/null, wait. Target: dominated by process
// start, a few milliseconds.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <stdexcept>
#include <string>

#include "bench.hpp"

extern char** environ;

DOBSHAPE_BENCH(cli_design_paper) {
    static const std::string cli = DOBSHAPE_CLI_PATH;
    static const std::string spec = std::string(DOBSHAPE_SOURCE_DIR) + "/paper_repro/paper_spec.json";
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    std::string a0 = cli, a1 = "design", a2 = spec;
    char* argv[] = {a0.data(), a1.data(), a2.data(), nullptr};
    pid_t pid = 0;
    const int rc = posix_spawn(&pid, cli.c_str(), &fa, nullptr, argv, environ);
    posix_spawn_file_actions_destroy(&fa);
    if (rc != 0) throw std::runtime_error("cli_design_paper: cannot spawn " + cli);
    int status = 0;
    waitpid(pid, &status, 0);
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) throw std::runtime_error("cli_design_paper: dobshape design failed");
    dobshape::bench::keep(status);
}
