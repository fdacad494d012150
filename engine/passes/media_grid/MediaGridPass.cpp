#include "passes/media_grid/MediaGridPass.h"

#include <algorithm>

#include "core/Error.h"
#include "core/Log.h"
#include "passes/common/MediaMath.h"
#include "shared/Media.h"
#include "shared/Views.h"

namespace ml {

PassDescriptor MediaGridPass::describe() {
  PassDescriptor d;
  d.name = "media_grid";
  d.summary = "the medium's density grid as a 3D texture (box-filtered to media.max_resolution), brick majorants, "
              "and its block (transform, σ_t scale, albedo, g)";
  d.create = [] { return std::make_unique<MediaGridPass>(); };
  d.registerSettings = [](PropertyRegistry& r, const PassRegistry&) {
    r.addInt("media.max_resolution", 256, 8, 1024, "texels",
             "largest side of the density texture; larger grids are box-filtered down by an integer factor");
    r.addEnum("media.transmittance", "avsm", {"avsm", "raymarch"},
              "transmittance toward the lights: adaptive volumetric shadow maps, or marching every shadow ray "
              "through the grid (the reference)");
    r.addEnum("media.integrator", "brute", {"brute", "epipolar"},
              "single scattering along camera rays: every pixel marched, or epipolar sampling [ED10]");
    r.addFloat("media.step", 1.0, 0.05, 64.0, "voxels", "ray-marching step of camera rays");
    r.addFloat("media.shadow_step", 2.0, 0.05, 64.0, "voxels",
               "media.transmittance = raymarch: ray-marching step of the shadow rays toward the lights (coarser than "
               "media.step: llvmpipe ends a shader's loops after 65535 iterations in all, engine/gl/DriverQuirks.h)");
    r.addBool("media.jitter", true, "jitter the first camera-ray sample per pixel (noise instead of banding)");
    r.addInt("media.coarse_level", 2, 0, 6, "mip level",
             "the density grid's mip level (2^level voxels a side, box-filtered) that the VPLs' transmittance rays "
             "march (8 samples a ray): media_vpl, media_compensation and vpl_gather (VPL to receiver)");
  };
  d.enabled = [](const Scene& scene, const Settings&) { return !scene.media.empty(); };
  d.outputs = {
      {"media_grid.density", ResourceKind::Texture3D, gl::Format::R16F,
       SizeRule::byPass("the grid's active box + 1 voxel, / ceil(longest side / media.max_resolution)"),
       "density (σ_t = sigma_t_scale · density), with a box-filtered mip chain", std::nullopt, {}},
      {"media_grid.majorant", ResourceKind::Texture3D, gl::Format::R32F,
       SizeRule::byPass("density texels / ML_MEDIA_BRICK"), "max density per brick (empty-space skipping)",
       std::nullopt, {}},
      {"media_grid.block", ResourceKind::Buffer, gl::Format::RGBA32F, SizeRule::bytes(sizeof(gpu::MediumGpu)),
       "MediumBlock (shared/Media.h)", std::nullopt, {}},
      {"media_grid.majorant_view", ResourceKind::Texture2D, gl::Format::RGBA32F,
       SizeRule::byPass("bricks x by y"), "the majorant grid seen along z: max over z of each brick, / the grid's max",
       std::nullopt, {{"majorant", ML_VIEW_STRETCHED, 'L', "the majorant bricks (max along z), white = densest"}}},
  };
  return d;
}

void MediaGridPass::setup(const FrameContext& c) {
  const Medium& m = c.scene.media.front();
  const int maxResolution = c.settings.getInt("media.max_resolution");
  if (&m != mMedium || maxResolution != mMaxResolution) {
    mMedium = &m;
    mMaxResolution = maxResolution;
    const media::Downsampled grid = media::downsample(m.grid, maxResolution);
    if (grid.factor > 1)
      logInfo("media_grid: ", m.name, ": ", m.grid.size.x, "x", m.grid.size.y, "x", m.grid.size.z,
              " voxels box-filtered by ", grid.factor, " to ", grid.size.x, "x", grid.size.y, "x", grid.size.z,
              " (media.max_resolution ", maxResolution, ")");
    // A full mip chain: level 0 for camera and light rays, the coarse levels (media.coarse_level) for the many
    // short transmittance rays of the VPLs (media_vpl, vpl_gather, media_compensation).
    int levels = 1;
    while ((std::max({grid.size.x, grid.size.y, grid.size.z}) >> levels) > 0) ++levels;
    mDensity = gl::Texture::create3D(gl::Format::R16F, grid.size.x, grid.size.y, grid.size.z, gl::Filter::Linear,
                                     "media_grid.density", levels);
    mDensity.uploadFloats(grid.values.data());
    mDensity.generateMipmaps();
    glm::ivec3 bricks;
    const std::vector<float> majorants = media::brickMajorants(grid.values, grid.size, ML_MEDIA_BRICK, &bricks);
    mMajorant = gl::Texture::create3D(gl::Format::R32F, bricks.x, bricks.y, bricks.z, gl::Filter::Nearest,
                                      "media_grid.majorant");
    mMajorant.uploadFloats(majorants.data());
    // The debug view: each brick column's max along z, normalised, rows bottom-up as GL expects.
    const float top = std::max(*std::max_element(majorants.begin(), majorants.end()), 1e-30f);
    std::vector<float> view(size_t(bricks.x) * bricks.y * 4, 0.0f);
    for (int j = 0; j < bricks.y; ++j)
      for (int i = 0; i < bricks.x; ++i) {
        float column = 0.0f;
        for (int k = 0; k < bricks.z; ++k)
          column = std::max(column, majorants[(size_t(k) * bricks.y + j) * bricks.x + i]);
        float* px = &view[(size_t(j) * bricks.x + i) * 4];
        px[0] = px[1] = px[2] = column / top;
        px[3] = 1.0f;
      }
    mMajorantView = gl::Texture(gl::Format::RGBA32F, bricks.x, bricks.y, 0, gl::Filter::Nearest,
                                "media_grid.majorant_view");
    mMajorantView.uploadFloats(view.data());

    mFactor = grid.factor;
    mSize = grid.size;
    placeBlock(m);
    gpu::MediumGpu& block = mBlock;
    block.albedo = glm::vec4(m.albedo, 0.0f);
    block.gridSize = glm::ivec4(grid.size, ML_MEDIA_BRICK);
    block.bricks = glm::ivec4(bricks, 0);
  }
  // Every setup: the renderer may have reallocated the block's buffer.
  c.resources.getBuffer("media_grid.block").update(0, sizeof(mBlock), &mBlock);
  c.resources.put("media_grid.density", &mDensity);
  c.resources.put("media_grid.majorant", &mMajorant);
  c.resources.put("media_grid.majorant_view", &mMajorantView);
}

void MediaGridPass::placeBlock(const Medium& m) {
  // The texture spans size · factor source texels (zeros past the source's edge).
  DensityGrid spanned = m.grid;
  spanned.size = mSize * mFactor;
  mBlock.worldToUvw = spanned.worldToUvw();
  float voxel = 1e30f;
  for (int a = 0; a < 3; ++a) voxel = std::min(voxel, glm::length(glm::vec3(m.grid.indexToWorld[a])));
  mBlock.scaleGStep = glm::vec4(m.sigmaTScale, m.g, voxel * float(mFactor), 0.0f);
}

void MediaGridPass::sceneMoved(const FrameContext& c, const SceneChanges& changes) {
  if (!changes.media) return;
  placeBlock(c.scene.media.front());  // an animated medium: its grid's transform, nothing re-uploaded but the block
  c.resources.getBuffer("media_grid.block").update(0, sizeof(mBlock), &mBlock);
}

void MediaGridPass::execute(const FrameContext&) {}  // everything is uploaded in setup()

}  // namespace ml
