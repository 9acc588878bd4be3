#pragma once
namespace hb {
int cli_main(int argc, char** argv);
}
