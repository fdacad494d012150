#pragma once
// vpl_sample: chooses vpl_sample.count VPLs (engine/README.md, Formulas) from the spot lights' RSMs and, for
// vpl_sample.bounces > 1, from further-bounce RSMs rendered from a subset of the previous bounce's VPLs through
// paraboloid maps. Sampling warps a shifted Hammersley set through weight pyramids built on the GPU (importance
// by flux, or uniform over lit texels), so each VPL carries Φ_i = Φ_p / (N P_p). Everything stays on the GPU.
// With a medium, random walks from the spot lights through it (CPU: MediaWalk.h, Embree) add media VPLs after them.
// Reads rsm.*; writes the buffer vpl_sample.vpls (VplGpu: vpl_sample.count of them bounce by bounce, then two slots
// per walk VPL, passes/common/VplSlots.h).
#include <memory>
#include <vector>

#include "gl/Program.h"
#include "passes/Pass.h"
#include "passes/common/RsmTargets.h"
#include "passes/micro/MicroHierarchyGpu.h"
#include "passes/vpl_sample/MediaWalk.h"
#include "shared/Vpl.h"

namespace ml {

class VplSamplePass final : public Pass {
 public:
  static PassDescriptor describe();
  static void registerSettings(PropertyRegistry& registry);
  VplSamplePass();
  void setup(const FrameContext& context) override;
  void execute(const FrameContext& context) override;
  bool reloadShaders() override;
  // Moved objects: the bounce point set, the media walker's geometry and the emitters' power are rebuilt; a moved
  // medium: the walker.
  void sceneMoved(const FrameContext& context, const SceneChanges& changes) override;

  // The paraboloid RSMs of the last bounce rendered (for tests and the viewer); empty layers when bounces = 1.
  const gl::Texture& bounceFlux() const { return mBounce.flux(); }
  // The source table of the last bounce sampled with proportional shares (manylight::SharedSource each; for tests).
  const gl::Buffer& sharedSourceTable() const { return mShares; }

 private:
  // Builds the weight pyramids of `layers` layers of the RSM in (position, normal, flux) and writes `count`
  // VPLs from index `first` on.
  // How the VPLs are shared among the layers: chosen by weight (one CDF over all layers); fixed shares
  // (manylight::layerStratum: a VPL stays with its source); or shares in proportion to the weights with the first
  // VPL of each layer at the front (manylight::layerShares; the next bounce's sources, manylight::sharedSources,
  // left in mShares).
  enum class LayerSampling { ByWeight, Fixed, Shared };
  void sampleFrom(const gl::Texture& position, const gl::Texture& normal, const gl::Texture& flux, int layers,
                  int count, int first, int bounce, int stream, const FrameContext& c,
                  LayerSampling sampling = LayerSampling::ByWeight);
  int emitterShareOfFirstBounce(const FrameContext& c, int firstBounce, bool spots, bool emitters);
  // fromShares: the previous bounce was sampled with LayerSampling::Shared from `sources` layers, so source s is
  // entry s of the source table its sampling wrote (manylight::sharedSources); otherwise sources are spread evenly.
  void renderBounceRsm(int sources, int previousFirst, int previousCount, float offset, bool fromShares,
                       const FrameContext& c);
  // bounce_visibility = ism: the same maps splatted from surface points (imperfect RSMs).
  void splatBounceRsm(int sources, int previousFirst, int previousCount, float offset, bool fromShares,
                      const FrameContext& c);
  // bounce_visibility = micro: the same maps micro-rendered from micro's point hierarchy (bounce_micro.comp, .frag).
  void microBounceRsm(int sources, int previousFirst, int previousCount, float offset, bool fromShares,
                      const FrameContext& c);
  // The source of bounce RSM s: its VPL index, and the share it is weighted by (uSourceShare, −1: uSourceScale).
  static void setSource(gl::Program& program, int s, int sources, int previousFirst, int previousCount, float offset,
                        bool fromShares);
  void buildBouncePoints(const FrameContext& c, int pointsPerSource, int sources);
  // Scenes with a medium: the random walks (CPU, MediaWalk.h) uploaded after the surface VPLs.
  void walkMedium(const FrameContext& c);
  // vpl_sample.tail: the last bounce's flux × 1/(1 − r) (tail.comp); counts as vplCountsPerBounce; automatic: auto's
  // conditions.
  void applyTail(const std::vector<int>& counts, bool automatic, const FrameContext& c);
  static void bindBounceTransmittance(const FrameContext& c, gl::Program& program);

  gl::Program mWeights, mPyramid, mSample, mTail, mBounceRsm, mBouncePoints, mBounceMicro, mBounceMicroResolve;
  MicroHierarchyGpu mMicro;       // bounce_visibility = micro
  gl::Buffer mMicroDepth, mMicroNodes;  // per texel of every layer: nearest distance bits, the node that has it
  gl::Buffer mSourceList;                // per layer: its source VPL (sources spread evenly)
  gl::Buffer mPoints;  // BouncePoint (bounce_points.vert), `sources` slices of `points` each
  int mPointSlices = 0, mPointsPerSlice = 0;
  const Scene* mPointScene = nullptr;
  gl::Buffer mPyramids;
  gl::Buffer mShares;  // the sources of the last bounce sampled with LayerSampling::Shared (SharedSource each)
  RsmTargets mBounce;
  std::unique_ptr<MediaWalker> mWalker;
  const Scene* mWalkScene = nullptr;
  std::vector<float> mWalkKey;
  std::vector<gpu::VplGpu> mWalkSlots;
  const Scene* mPowerScene = nullptr;
  double mEmitterPower = 0.0;
};

}  // namespace ml
