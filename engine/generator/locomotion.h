// Internal to engine/generator: the locomotion motions (walk, jump), sampled frame by frame with
// leg IK so that stance feet stay exactly where they were put down.
#pragma once

#include "engine/generator/author.h"

#include <vector>

namespace tactile::gen {

void author_walk(const Author& a, float fps, std::vector<Pose>& poses,
                 std::vector<FrameAnnotation>& frames);
void author_jump(const Author& a, float fps, std::vector<Pose>& poses,
                 std::vector<FrameAnnotation>& frames);

} // namespace tactile::gen
