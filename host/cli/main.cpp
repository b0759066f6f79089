// The subdiv program: everything is in the subdiv_host library (cli.cpp).
#include "cli/cli.hpp"

int main(int argc, char** argv) { return subdiv::host::run_cli(argc, argv); }
