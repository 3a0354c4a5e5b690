#include <iostream>

#include "facecap/app/run.h"

int main(int argc, char** argv) { return facecap::app::Run(argc, argv, std::cerr); }
