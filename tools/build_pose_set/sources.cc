// SPDX-License-Identifier: MIT
#include "sources.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <regex>

#include "bodyfit/core/error.h"
#include "bodyfit/motion/asf_amc.h"
#include "bodyfit/motion/bvh.h"
#include "bodyfit/motion/deepmimic.h"
#include "bodyfit/motion/joint_map.h"

namespace bodyfit::tools {
namespace {

namespace fs = std::filesystem;

constexpr const char* kCmuLicense =
    "CMU Graphics Lab Motion Capture Database: free for any use, including in commercial products; the data "
    "itself (even converted) may not be resold";
constexpr const char* kCmuAttribution =
    "The data used in this project was obtained from mocap.cs.cmu.edu. The database was created with funding "
    "from NSF EIA-0196217.";

// CMU ASF/BVH lengths: inches / 0.45 (the CMU FAQ's conversion).
constexpr double kCmuMetresPerUnit = 0.0254 / 0.45;

std::vector<std::string> FilesUnder(const fs::path& root, const std::vector<std::string>& extensions) {
  std::vector<std::string> out;
  if (!fs::is_directory(root)) return out;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (!e.is_regular_file()) continue;
    std::string ext = e.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
    if (std::find(extensions.begin(), extensions.end(), ext) != extensions.end()) out.push_back(e.path().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string Relative(const std::string& path, const fs::path& base) {
  return fs::path(path).lexically_relative(base).generic_string();
}

std::string Stem(const std::string& path) { return fs::path(path).stem().string(); }

}  // namespace

bool AccadTake(const std::string& stem, std::string* take, int* split) {
  // Female1_<code>_<name>: A07-A10 crouch -> crouch to lie -> lie -> lie to crouch (one sequence),
  // A11/A12 crawls, B24/B25 walk to and from a crouch, C26/C27 run to and from a crouch, D4 floor
  // work. Test: the crouch-lie sequence (deep crouch, lying: 716 of 3,148 frames); validation: the
  // run-crouch pair (174); train: the rest (crawls, walk-crouch, floor work; 2,258).
  static const std::map<std::string, std::pair<std::string, int>> table = {
      {"A07", {"crouch-lie", 2}}, {"A08", {"crouch-lie", 2}}, {"A09", {"crouch-lie", 2}}, {"A10", {"crouch-lie", 2}},
      {"A11", {"crawl", 0}},      {"A12", {"crawl", 0}},      {"B24", {"walk-crouch", 0}}, {"B25", {"walk-crouch", 0}},
      {"C26", {"run-crouch", 1}}, {"C27", {"run-crouch", 1}}, {"D4", {"floor-work", 0}}};
  const std::regex name_re(R"(Female1_([A-Z]\d+)_.+)");
  std::smatch m;
  if (!std::regex_match(stem, m, name_re)) return false;
  const auto it = table.find(m[1].str());
  if (it == table.end()) return false;
  *take = "accad:Female1:" + it->second.first;
  *split = it->second.second;
  return true;
}

const std::vector<SourceSpec>& Sources() {
  static const std::vector<SourceSpec> sources = {
      {"bandai_namco", "Bandai Namco Research Motion Dataset 1 and 2 (BVH, 30 fps, 3 actors, standing motions)",
       "CC BY-NC 4.0", true,
       "Bandai Namco Research Motion Dataset (Kobayashi et al., 2023, arXiv:2306.08861), CC BY-NC 4.0: "
       "non-commercial use only"},
      {"cmu_bvh", "CMU mocap samples in three BVH conversions (amc2bvh, 3dsMax and Daz naming)", kCmuLicense, false,
       kCmuAttribution},
      {"cmu_asf_amc", "CMU mocap 01_01 and 11_01 in the original ASF/AMC (fairmotion test data)", kCmuLicense, false,
       kCmuAttribution},
      {"cmu_deepmimic", "CMU trials retargeted to DeepMimic humanoid3d (arpspoof/Jump, MIT repository)", kCmuLicense,
       false, kCmuAttribution},
      {"hdm05", "HDM05 cut clips (ASF/AMC, 120 Hz, 5 actors): squats, lying down, kicks, hops, floor reaches",
       "CC BY-SA 3.0", false,
       "HDM05 motion capture database (Mueller et al., 2007), CC BY-SA 3.0: attribution, share-alike"},
      {"deepmimic", "DeepMimic demo clips (xbpeng/DeepMimic): flips, cartwheel, crawl, get-ups, rolls, kicks",
       "MIT (xbpeng/DeepMimic, (c) 2018 Xue Bin Peng); capture origin not stated", false,
       "DeepMimic motion clips, (c) 2018 Xue Bin Peng, MIT licence"},
      {"cmu_daz_sitting",
       "CMU 01_08, 13_01, 13_30, 14_27-14_32 in cgspeed's Daz-friendly BVH (sitting_crouching): stool sitting and "
       "standing up, squats, playground sitting and lowering to the ground",
       kCmuLicense, false,
       std::string(kCmuAttribution) + " BVH conversion by B. Hahne (cgspeed), which adds no restriction."},
      {"accad", "ACCAD Open Motion Project, Female1 (sitting_crouching): crouches, crouch to lying, lying, crawling, "
                "floor work", "CC BY 3.0", false,
       "Motion capture data from the Open Motion Project by ACCAD/The Ohio State University, licensed under CC BY 3.0"},
  };
  return sources;
}

std::vector<ClipSpec> DiscoverClips(const std::string& mocap_dir, std::vector<std::string>* notes) {
  const fs::path root(mocap_dir);
  std::vector<ClipSpec> clips;
  const auto missing = [&](const fs::path& dir) {
    if (fs::is_directory(dir)) return false;
    notes->push_back("missing folder " + dir.string() + " (not unpacked?): skipped");
    return true;
  };
  // 0 Bandai Namco: take = dataset + content + style (dataset 2 has many takes of each).
  {
    const fs::path base = root / "bandai_namco";
    if (!missing(base)) {
      const std::regex name_re(R"(dataset-(\d)_(.+)_(\d+)$)");
      for (const std::string& f : FilesUnder(base / "dataset", {".bvh"})) {
        ClipSpec c;
        c.source = 0;
        c.path = f;
        c.name = Relative(f, base);
        c.format = ClipFormat::kBvh;
        c.metres_per_unit = 0.01;
        std::smatch m;
        const std::string stem = Stem(f);
        c.take = std::regex_match(stem, m, name_re) ? "bandai:" + m[1].str() + ":" + m[2].str() : "bandai:" + stem;
        clips.push_back(c);
      }
    }
  }
  // 1 CMU BVH samples: take = CMU subject where known, else the clip.
  {
    const fs::path base = root / "cmu_samples";
    if (!missing(base)) {
      for (const std::string& f : FilesUnder(base, {".bvh"})) {
        ClipSpec c;
        c.source = 1;
        c.path = f;
        c.name = Relative(f, base);
        c.format = ClipFormat::kBvh;
        if (c.name.find("standard.bvh") != std::string::npos) continue;  // the Daz rest skeleton, no motion
        if (c.name.rfind("papagina", 0) == 0) {
          c.metres_per_unit = 0.01;  // Daz-friendly release: centimetres
          c.take = "cmu-daz:" + fs::path(c.name).parent_path().filename().string() + "/" + Stem(f);
        } else {
          c.metres_per_unit = kCmuMetresPerUnit;
          const std::string stem = Stem(f);
          c.take = "cmu:" + stem.substr(0, stem.find('_'));
        }
        clips.push_back(c);
      }
    }
  }
  const fs::path extra = root / "extra_poses";
  // 2 CMU ASF/AMC (fairmotion): skeleton = <subject>.asf beside the clip.
  {
    const fs::path base = extra / "facebookresearch_fairmotion";
    if (!missing(base)) {
      for (const std::string& f : FilesUnder(base, {".amc"})) {
        ClipSpec c;
        c.source = 2;
        c.path = f;
        c.name = Relative(f, extra);
        c.format = ClipFormat::kAsfAmc;
        const std::string stem = Stem(f);
        const std::string subject = stem.substr(0, stem.find('_'));
        c.skeleton_path = (fs::path(f).parent_path() / (subject + ".asf")).string();
        c.take = "cmu:" + subject;
        clips.push_back(c);
      }
    }
  }
  // 3 CMU trials in DeepMimic form (arpspoof/Jump).
  {
    const fs::path base = extra / "arpspoof_Jump";
    if (!missing(base)) {
      for (const std::string& f : FilesUnder(base / "data" / "vae", {".txt"})) {
        ClipSpec c;
        c.source = 3;
        c.path = f;
        c.name = Relative(f, extra);
        c.format = ClipFormat::kDeepMimic;
        c.skeleton_path = (base / "data" / "characters" / "humanoid3d.txt").string();
        const std::string stem = Stem(f);
        c.take = "cmu:" + stem.substr(0, stem.find('_'));
        clips.push_back(c);
      }
    }
  }
  // 4 HDM05: skeleton HDM_<actor>.asf (one copy per actor somewhere in the tree); take = actor + class.
  {
    const fs::path base = extra / "zhangchi8620_JointLearning-HDM05";
    if (!missing(base)) {
      std::map<std::string, std::string> asf_of_actor;
      for (const std::string& f : FilesUnder(base, {".asf"})) {
        const std::string stem = Stem(f);  // HDM_bd
        asf_of_actor[stem.substr(stem.find('_') + 1)] = f;
      }
      const std::regex name_re(R"(HDM_([a-z]+)_([A-Za-z0-9]+)_(\d+)_(\d+)$)");
      for (const std::string& f : FilesUnder(base, {".amc"})) {
        ClipSpec c;
        c.source = 4;
        c.path = f;
        c.name = Relative(f, extra);
        c.format = ClipFormat::kAsfAmc;
        std::smatch m;
        const std::string stem = Stem(f);
        if (!std::regex_match(stem, m, name_re) || asf_of_actor.count(m[1].str()) == 0) {
          notes->push_back(c.name + ": no HDM_<actor>_<class>_<n>_<rate> name or no skeleton for the actor: skipped");
          continue;
        }
        c.skeleton_path = asf_of_actor[m[1].str()];
        c.amc_fps = std::stod(m[4].str());
        c.take = "hdm05:" + m[1].str() + ":" + m[2].str();
        clips.push_back(c);
      }
    }
  }
  // 5 DeepMimic demo clips.
  {
    const fs::path base = extra / "xbpeng_DeepMimic";
    if (!missing(base)) {
      for (const std::string& f : FilesUnder(base / "data" / "motions", {".txt"})) {
        ClipSpec c;
        c.source = 5;
        c.path = f;
        c.name = Relative(f, extra);
        c.format = ClipFormat::kDeepMimic;
        c.skeleton_path = (base / "data" / "characters" / "humanoid3d.txt").string();
        c.take = "deepmimic:" + Stem(f);
        clips.push_back(c);
      }
    }
  }
  const fs::path sitting = root / "sitting_crouching";
  // 6 CMU, cgspeed Daz-friendly release (cm, 120 fps, frame 0 an added reference pose). Take = CMU
  // subject, as for the other CMU sources, so subject 13 (already a test take) stays held out.
  {
    if (!missing(sitting)) {
      for (const char* dir : {"cmu_daz_AtelierCircle_CMU-MoCap-01-09", "cmu_daz_AtelierCircle_CMU-MoCap-10-14"}) {
        for (const std::string& f : FilesUnder(sitting / dir, {".bvh"})) {
          ClipSpec c;
          c.source = 6;
          c.path = f;
          c.name = Relative(f, sitting);
          c.format = ClipFormat::kBvh;
          c.metres_per_unit = 0.01;
          c.first_frame_added = true;
          const std::string stem = Stem(f);
          c.take = "cmu:" + stem.substr(0, stem.find('_'));
          clips.push_back(c);
        }
      }
    }
  }
  // 7 ACCAD Female1 (cm, 30 fps). One performer and session, so takes group the clips that continue
  // one another; their splits are fixed (AccadTake) so that the test split gets crouching and lying.
  {
    const fs::path base = sitting / "accad_female1_via_petrfrantal_Body";
    if (fs::is_directory(sitting)) {
      for (const std::string& f : FilesUnder(base, {".bvh"})) {
        ClipSpec c;
        c.source = 7;
        c.path = f;
        c.name = Relative(f, sitting);
        c.format = ClipFormat::kBvh;
        c.metres_per_unit = 0.01;
        if (!AccadTake(Stem(f), &c.take, &c.fixed_split)) {
          notes->push_back(c.name + ": not in the ACCAD take table (sources.cc AccadTake): skipped");
          continue;
        }
        clips.push_back(c);
      }
    }
  }
  if (fs::is_directory(extra / "NVIDIA-Omniverse_IsaacGymEnvs"))
    notes->push_back(
        "extra_poses/NVIDIA-Omniverse_IsaacGymEnvs: not read (amp_humanoid_cartwheel.npy is a pickled poselib object "
        "and 49_08_cmu.fbx binary FBX; both are CMU 49_08, whose cartwheels arpspoof_Jump gives in DeepMimic form)");
  return clips;
}

namespace {

// Largest rotation (rad) between two frames of the source joints that drive SMPL joints 0..19
// (wrists and hands excluded: the Daz clips' hands jitter by 40+ deg from frame to frame).
double LargestJointRotation(const MotionFrame& a, const MotionFrame& b, const std::vector<int>& joints) {
  double worst = 0;
  for (int j : joints)
    worst = std::max(worst, Eigen::AngleAxisd(a.world_from_joint[j].transpose() * b.world_from_joint[j]).angle());
  return worst;
}

}  // namespace

bool FirstFrameIsAdded(const Motion& motion) {
  if (motion.num_frames() < 3) return false;
  const JointMap map = DetectJointMap(motion.skeleton, motion.source);
  std::vector<int> joints;
  for (int j = 0; j < kLeftWrist; ++j)
    if (!map.source[j].empty()) joints.push_back(motion.skeleton.Find(map.source[j]));
  // Thresholds: a real 30 fps dash turns a forearm by up to ~30 deg per frame; the Daz clips'
  // first frame is 90-110 deg off, the next step 30-50 deg (their arms swing in from it).
  const double jump = LargestJointRotation(motion.frames[0], motion.frames[1], joints);
  return jump > 60.0 * kDegToRad && jump > 2.0 * LargestJointRotation(motion.frames[1], motion.frames[2], joints);
}

Motion LoadClip(const ClipSpec& clip, int* dropped_frames) {
  Motion motion = LoadClipFrames(clip, dropped_frames);
  if (*dropped_frames == 0 && FirstFrameIsAdded(motion)) {
    const double t1 = motion.times[1];
    motion.frames.erase(motion.frames.begin());
    motion.times.erase(motion.times.begin());
    for (double& t : motion.times) t -= t1;
    *dropped_frames = 1;
  }
  return motion;
}

Motion LoadClipFrames(const ClipSpec& clip, int* dropped_frames) {
  *dropped_frames = 0;
  switch (clip.format) {
    case ClipFormat::kBvh: {
      const BvhClip bvh = ReadBvh(clip.path);
      if (clip.first_frame_added) {
        BODYFIT_CHECK(bvh.num_frames > 1) << clip.path << ": first frame marked as added, but the clip has only one";
        *dropped_frames = 1;
        return BvhToMotion(bvh, clip.metres_per_unit, 1);
      }
      // An added rest-pose frame 0: every joint the retarget reads has zero rotation.
      Motion motion = BvhToMotion(bvh, clip.metres_per_unit);
      const JointMap map = DetectJointMap(motion.skeleton, clip.path);
      std::vector<std::string> used;
      for (int j = 0; j < kNumJoints; ++j)
        for (const std::string& name : {map.source[j], map.bone_end[j]})
          if (!name.empty()) used.push_back(name);
      if (bvh.num_frames > 1 && BvhFrameIsRestPose(bvh, 0, used) && !BvhFrameIsRestPose(bvh, 1, used)) {
        *dropped_frames = 1;
        return BvhToMotion(bvh, clip.metres_per_unit, 1);
      }
      return motion;
    }
    case ClipFormat::kAsfAmc: {
      static std::map<std::string, AsfSkeleton> cache;
      auto it = cache.find(clip.skeleton_path);
      if (it == cache.end()) it = cache.emplace(clip.skeleton_path, ReadAsf(clip.skeleton_path)).first;
      return AsfAmcToMotion(it->second, ReadAmc(clip.path, it->second), clip.amc_fps);
    }
    case ClipFormat::kDeepMimic: {
      static std::map<std::string, DeepMimicCharacter> cache;
      auto it = cache.find(clip.skeleton_path);
      if (it == cache.end()) it = cache.emplace(clip.skeleton_path, ReadDeepMimicCharacter(clip.skeleton_path)).first;
      return DeepMimicToMotion(it->second, ReadDeepMimicMotion(clip.path, it->second));
    }
  }
  BODYFIT_CHECK(false) << clip.path << ": unknown clip format";
  return Motion();
}

}  // namespace bodyfit::tools
