// SPDX-License-Identifier: MIT
// The motion-capture sources of shared/data/mocap (unpacked into the build tree): their licences,
// where their clips are, how each clip is read, and the "take" that keeps related clips in one split.
#pragma once

#include <string>
#include <vector>

#include "bodyfit/motion/motion.h"

namespace bodyfit::tools {

struct SourceSpec {
  std::string name;         // e.g. "bandai_namco"
  std::string description;  // one line
  std::string license;
  bool non_commercial = false;
  std::string attribution;
};

enum class ClipFormat { kBvh, kAsfAmc, kDeepMimic };

struct ClipSpec {
  int source = 0;             // index into Sources()
  std::string path;           // file to read
  std::string name;           // path inside the unpacked archive (stored in the pose set)
  ClipFormat format = ClipFormat::kBvh;
  std::string skeleton_path;  // .asf or humanoid3d.txt
  double metres_per_unit = 0.01;  // BVH only
  double amc_fps = 120.0;         // AMC only (the files store no rate)
  std::string take;               // split group: related clips share it
  // BVH only: frame 0 is an added reference pose (the cgspeed Daz-friendly CMU release, README
  // "sitting_crouching"): always dropped, without the rest-pose or jump tests.
  bool first_frame_added = false;
  // 0 train, 1 validation, 2 test: the take's split is chosen by hand instead of by the hash fill
  // (-1). Used where a source has too few takes for the fill to give each split one (ACCAD: one
  // performer, five groups of clips), so that the held-out split gets the source's hard poses.
  int fixed_split = -1;
};

// The eight sources, in the order used everywhere (pose-set source ids; new sources go last).
const std::vector<SourceSpec>& Sources();

// Every clip under `mocap_dir` (which holds bandai_namco/, cmu_samples/, extra_poses/,
// sitting_crouching/ as unpacked from shared/data/mocap), sorted by name within each source. Missing folders are reported in
// `notes` and skipped; clips that are not read (the .npy cartwheel, the .fbx) are noted too.
std::vector<ClipSpec> DiscoverClips(const std::string& mocap_dir, std::vector<std::string>* notes);

// The take and fixed split (0 train, 1 validation, 2 test) of an ACCAD Female1 clip from its file
// stem ("Female1_A07_Crouch"); false for a clip not in the table.
bool AccadTake(const std::string& stem, std::string* take, int* split);

// Reads a clip and runs its forward kinematics. Drops an added frame 0, counting it in
// *dropped_frames: frame 0 of a clip marked first_frame_added, a BVH rest-pose frame (every joint the retarget reads at zero rotation), or any
// first frame that jumps (a body joint turns > 60 deg to frame 1, and more than twice as far as
// any does from frame 1 to 2; wrists and hands are not looked at), like the T-pose frame the
// Daz-friendly CMU clips start with (its legs and spine already near the first real frame).
Motion LoadClip(const ClipSpec& clip, int* dropped_frames);
Motion LoadClipFrames(const ClipSpec& clip, int* dropped_frames);  // without the jump test
bool FirstFrameIsAdded(const Motion& motion);

}  // namespace bodyfit::tools
