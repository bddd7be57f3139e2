// libFuzzer target: the BVH motion-capture reader and the retargeting onto the person.
// Input: the BVH text. A clip that parses is retargeted (a hierarchy without the limbs the
// person needs is a g2p::Error); a motion that retargets is played on a participant at a few
// times (looping and held) through forward kinematics, whose output must be finite.

#include <cmath>
#include <cstdlib>
#include <string>

#include "fuzz_util.h"
#include "g2p/sim/bvh.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace g2p;
  if (size > (1 << 20)) return 0;  // a clip of a MB is enough; bigger only costs time
  const std::string text(reinterpret_cast<const char*>(data), size);
  fuzz::ExpectOnlyProjectErrors([&] {
    const sim::BvhClip clip = sim::ParseBvh(text, "fuzz.bvh");
    if (clip.frames.size() * size_t(clip.channel_count) > 2'000'000) return;
    const sim::BvhMotion motion = sim::Retarget(clip);
    const sim::BodyDims dims = sim::DimsFor(sim::ParticipantStyle{});
    for (double t : {0.0, 0.05, 0.5, 3.0, 1e6}) {
      for (bool loop : {true, false}) {
        const sim::PersonPose pose = motion.At(t, dims, Pose2(1, 2, 0.3), loop);
        sim::SkeletonState sk;
        sim::ForwardKinematics(dims, pose, &sk);
        for (const auto& p : sk.keypoints)
          if (!p.allFinite()) std::abort();  // a clip of finite numbers must give a finite pose
      }
    }
  });
  return 0;
}
