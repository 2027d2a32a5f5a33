#include "app/cli/CliCommands.h"

int main(int argc, char** argv) { return actuate::runCli(argc, argv); }
