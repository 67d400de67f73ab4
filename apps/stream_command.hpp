// `advpr stream`: the live pipeline (advpr/live.hpp) on a video, a camera,
// a folder of images or image paths on standard input; one JSON line per frame.
#pragma once

namespace advpr_cli {
int streamCommand(int argc, char** argv);
}
