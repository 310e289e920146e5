#include "commands.h"

int main(int argc, char** argv) { return sacrwb::cli::main_entry(argc, argv); }
