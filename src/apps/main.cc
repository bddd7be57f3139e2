#include "commands.h"

int main(int argc, char** argv) { return g2p::apps::Main(argc, argv); }
