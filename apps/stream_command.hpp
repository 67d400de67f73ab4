// `advpr stream`: the live pipeline (core/src/live/live.hpp) on a video, a camera,
// a folder of images or image paths on standard input; one JSON line per frame.
#pragma once

namespace advpr_cli {
int streamCommand(int argc, char** argv);
}
