#!/usr/bin/env python3
"""Mutation checks anyone can rerun: each mutation breaks one shader or Rust line on purpose,
the tests named beside it must then fail, and the file is restored whatever happens.

    python3 tools/mutations.py                 # every mutation, then a Markdown table
    python3 tools/mutations.py --only temporal # the mutations whose name contains a text
    python3 tools/mutations.py --list          # the table of mutations without running them

Run from the repository root with the CI environment (`source .ci/env.sh`; a Vulkan driver for
the render tests). Each mutation rebuilds the crate and its test binary, so a full run takes
tens of minutes on lavapipe. A mutation is *caught* when the named tests build and then fail,
*survived* when they pass (a test that cannot fail: a defect), *did not build* when the mutated
code does not compile (the mutation itself is wrong). The baseline first runs every named test
unmutated: they must pass, or no row means anything.
"""

import argparse
import subprocess
import sys
import time
from pathlib import Path

RENDER = ["--test", "render", "--"]
LIB = ["--lib", "--"]

# name, file, the exact text to replace (it must occur once), its replacement, the tests (cargo
# test arguments after `--all-features`) that must catch it, and what the mutation breaks.
MUTATIONS = [
    (
        "cosine-arc-doubled",
        "src/render/shaders/hbao.wgsl",
        "return (frame.cos_gamma + 2.0 * theta * frame.sin_gamma - cos_double) * 0.25;",
        "return (frame.cos_gamma + 2.0 * theta * frame.sin_gamma - cos_double) * 0.5;",
        RENDER + ["estimators::cosine_hbao_matches_the_analytic_visibility_beside_a_wall"],
        "GTAO's inner integral loses its factor 1/4 (becomes 1/2)",
    ),
    (
        "hbao-open-floor-biased",
        "src/render/shaders/hbao.wgsl",
        "return clamp(1.0 - occluded / unoccluded, 0.0, 1.0);",
        "return clamp(0.98 - occluded / unoccluded, 0.0, 1.0);",
        RENDER + ["estimators::open_floor_is_exactly_one_on_every_pixel"],
        "the slice estimators darken every surface by 0.02",
    ),
    (
        "ssao-off-screen-counted-open",
        "src/render/shaders/ssao.wgsl",
        "visibility = 1.0 - occluded / valid;",
        "visibility = 1.0 - occluded / f32(#{KERNEL_SIZE});",
        RENDER + ["hard_cases::screen_edges_are_not_darkened", "ssao::ssao_matches_its_cpu_model"],
        "SSAO's samples outside the view count as open instead of being left out",
    ),
    (
        "bilateral-blur-depth-blind",
        "src/render/shaders/blur_bilateral.wgsl",
        "let depth_difference = (sample_depth - center_depth) * sharpness;",
        "let depth_difference = 0.0 * (sample_depth - center_depth) * sharpness;",
        RENDER + ["algorithms::blurs_match_their_cpu_twins"],
        "the bilateral blur ignores depth",
    ),
    (
        "box-blur-window-uniform",
        "src/render/shaders/blur_box.wgsl",
        "let weight = select(1.0, 0.5, abs(x) == 2) * select(1.0, 0.5, abs(y) == 2);",
        "let weight = 1.0;",
        RENDER + ["algorithms::blurs_match_their_cpu_twins"],
        "the box blur's outer rows weigh 1, not one half (5x5 instead of the 4x4 tile)",
    ),
    (
        "upsample-depth-blind",
        "src/render/shaders/upsample.wgsl",
        "let weight = bilinear * exp2(-d * d);",
        "let weight = bilinear + 0.0 * d;",
        RENDER + ["algorithms::half_resolution_blurs_and_upsample_match_their_cpu_twins"],
        "the half-resolution upsample ignores depth (bleeds across silhouettes)",
    ),
    (
        "pyramid-farthest-not-mean",
        "src/render/shaders/depth_pyramid.wgsl",
        "return dot(values, vec4(1.0)) / surfaces;",
        "return max(max(values.x, values.y), max(values.z, values.w));",
        RENDER + ["algorithms::depth_pyramid_levels_are_the_means_of_the_level_below"],
        "the depth pyramid keeps the farthest depth of a block, not the mean",
    ),
    (
        "history-blend-fixed",
        "src/render/shaders/temporal.wgsl",
        "result = mix(kept, current, blend);",
        "result = mix(kept, current, 1.0 / constants.max_frames);",
        RENDER + ["temporal::still_history_is_the_mean_of_the_frames_it_saw"],
        "the history blends 1/max_frames from its first frame (not the mean of its frames)",
    ),
    (
        "history-no-plane-test",
        "src/render/shaders/temporal.wgsl",
        "let same_plane = abs(dot(normal, seen - previous)) <= tolerance;",
        "let same_plane = tolerance >= 0.0;",
        RENDER + ["temporal::revealed_floor_starts_over_from_the_current_frame"],
        "static surfaces keep any history (no disocclusion test)",
    ),
    (
        "history-never-moving",
        "src/render/shaders/temporal.wgsl",
        "let moving = distance(local_of(rect, previous), previous_local) > MOVING_PIXELS;",
        "let moving = distance(local_of(rect, previous), previous_local) < 0.0;",
        RENDER + ["temporal::revealed_floor_starts_over_from_the_current_frame"],
        "moving surfaces are judged as static (their history is rejected or misplaced)",
    ),
    (
        "history-strata-in-tile-shader",
        "src/render/shaders/ao_common.wgsl",
        "return vec2(radical_inverse(n) + fine, sobol_second(n));",
        "return vec2(radical_inverse(n) / 16.0 + 0.0 * fine, sobol_second(n));",
        RENDER + ["temporal::sixteen_strata_match_the_twin_and_average"],
        "the shader's history strata keep each pixel's rotation in its tile's sixteenth",
    ),
    (
        "history-strata-in-tile-twin",
        "src/kernel.rs",
        "[radical_inverse(n) + fine, sobol_second(n)]",
        "[radical_inverse(n) / 16.0 + 0.0 * fine, sobol_second(n)]",
        LIB + ["kernel::"],
        "the CPU twin's history strata keep each pixel's rotation in its tile's sixteenth",
    ),
    (
        "back-faces-culled",
        "src/render/back_faces.rs",
        "cull_mode: Some(Face::Front),",
        "cull_mode: Some(Face::Back),",
        RENDER + ["thickness::back_faces_of_closed_boxes_are_their_far_sides"],
        "the back-face pass draws front faces",
    ),
    (
        "bitmask-exit-crossing-dropped",
        "src/render/shaders/hbao.wgsl",
        "        let continues = (*state).has_inside && dot(d, d) < constants.radius_squared",
        "        let continues = false && (*state).has_inside && dot(d, d) < constants.radius_squared",
        RENDER + ["thickness::bitmask_matches_its_cpu_twin_beside_a_crate_and_under_a_plank"],
        "the bitmask drops the arc up to where a solid leaves the radius",
    ),
    (
        "half-resolution-back-faces-between-pixels",
        "src/render/plan.rs",
        "true => [0.25, 0.25, size.x as f32 / 2.0, size.y as f32 / 2.0],",
        "true => [0.0, 0.0, size.x as f32 / 2.0, size.y as f32 / 2.0],",
        RENDER + ["reference::thin_object_halo_width_against_the_reference"],
        "the half-resolution back-face layer loses its quarter-texel shift: rasterised between four pixels",
    ),
    (
        "half-resolution-taps-off-the-grid",
        "src/render/shaders/hbao.wgsl",
        "    return local + 2 * vec2<i32>(round(max(distance, 2.0) * 0.5 * direction));",
        "    return step_pixel(local, direction, distance);",
        RENDER + ["reference::thin_object_halo_width_against_the_reference"],
        "half-resolution taps under back faces land on any pixel, not the grid's whose back faces the layer holds",
    ),
    (
        "constants-fields-reordered",
        "src/render/constants.rs",
        "    sine_bias: f32,\n    /// gl_ssao's normalisation of the biased sines, `1 / (1 - sine_bias)`.\n"
        "    gl_ssao_scale: f32,",
        "    /// gl_ssao's normalisation of the biased sines, `1 / (1 - sine_bias)`.\n"
        "    gl_ssao_scale: f32,\n    sine_bias: f32,",
        LIB + ["layout_tests"],
        "two fields of HbaoConstants swap in Rust, not in hbao.wgsl",
    ),
    (
        "radius-not-clamped",
        "src/settings/algorithms.rs",
        'radius: clamp_value(self.radius, d.radius, ranges::RADIUS, "radius", messages),',
        "radius: self.radius,",
        LIB + ["settings::"],
        "HBAO's radius is not sanitized (NaN or 0 reach the GPU)",
    ),
    (
        "prepass-never-removed",
        "src/lib.rs",
        "        } else if !needed && added {\n            commands.entity(camera).remove::<(P, M)>();\n        }",
        "        } else if !needed && added && needed {\n            commands.entity(camera).remove::<(P, M)>();\n        }",
        RENDER
        + [
            "temporal::motion_vector_prepass_exists_only_while_a_history_needs_it",
            "switching::each_algorithm_gets_only_the_prepass_it_reads",
        ],
        "a prepass the plugin added stays after the settings stop reading it",
    ),
    (
        "binding-renumbered-in-wgsl",
        "src/render/shaders/temporal.wgsl",
        "@group(0) @binding(9) var history_in: texture_2d<u32>;",
        "@group(0) @binding(8) var history_in: texture_2d<u32>;",
        LIB + ["bindings::"],
        "a shader declares a binding at another index than the layout and the bind group",
    ),
    (
        "binding-missing-from-a-pass",
        "src/render/bindings.rs",
        "bindings.extend(self.reads_back_faces().then_some(BackFaceDepth));",
        "bindings.extend(self.reads_back_faces().then_some(BackFaceDepth).filter(|_| false));",
        RENDER + ["thickness::back_faces_of_closed_boxes_are_their_far_sides"],
        "the back-face pass's depth is left out of HBAO's layout and bind group",
    ),
    (
        "gl-ssao-doubling-dropped",
        "src/render/shaders/hbao_thesis.wgsl",
        "return clamp(1.0 - ao * 2.0, 0.0, 1.0);",
        "return clamp(1.0 - ao * 1.5, 0.0, 1.0);",
        RENDER + ["estimators::hbao_estimators_and_ssao_plus_match_their_cpu_twins"],
        "gl_ssao's 1 - 2 AO becomes 1 - 1.5 AO (the thesis estimator, in its own file)",
    ),
    (
        "workgroup-size-changed-in-one-shader",
        "src/render/shaders/blur_box.wgsl",
        "@compute @workgroup_size(8, 8, 1)",
        "@compute @workgroup_size(16, 8, 1)",
        LIB + ["plan::tests::shared_numbers_are_the_plans"],
        "one shader's workgroup differs from the one the plan dispatches for",
    ),
    (
        "history-rounding-stalls",
        "src/render/shaders/temporal.wgsl",
        "        stored = stored_visibility(result, kept, current);",
        "        stored = result;",
        RENDER + ["temporal::lost_shadows_fade_all_the_way"],
        "the history rounds to nearest only, and stalls 8 steps short of a steady input",
    ),
    (
        "slot-requested-on-every-device",
        "src/render/mod.rs",
        "    if !supported {\n        // Nothing below runs",
        "    if !supported && false {\n        // Nothing below runs",
        RENDER + ["devices::webgpu_default_limits_render_exactly_as_without_ao"],
        "a device without the PBR slot runs the passes anyway (the game quits on a validation error)",
    ),
    (
        "pass-timestamps-unflushed-on-cpu",
        "src/render/pass_timestamps.rs",
        "        cpu_adapter: world.resource::<RenderAdapterInfo>().device_type",
        "        cpu_adapter: false && world.resource::<RenderAdapterInfo>().device_type",
        RENDER + ["devices::browser_webgpu_times_every_pass_and_the_budget_moves"],
        "pass timestamps on lavapipe are stamped at the next flush (every pass reads about 0.06 ms)",
    ),
    (
        "moving-depth-tolerance-widened",
        "src/render/shaders/temporal.wgsl",
        "const MOVING_DEPTH_TOLERANCE: f32 = 0.05;",
        "const MOVING_DEPTH_TOLERANCE: f32 = 0.5;",
        RENDER + ["temporal::a_moving_surface_never_takes_a_deeper_surfaces_history"],
        "a moving surface takes the history of a surface 20 % deeper behind it",
    ),
    (
        "taa-history-off",
        "src/settings/temporal.rs",
        "Self::WithTaa { max_frames } if taa => Self::Accumulate { max_frames },",
        "Self::WithTaa { .. } if taa => Self::Off,",
        RENDER + ["flicker::under_taa_the_default_and_fast_flicker"],
        "the default keeps no history under TAA: the blurred AO moves with TAA's jitter",
    ),
    (
        "taa-noise-moves-every-frame",
        "src/render/shaders/ao_common.wgsl",
        "#else\n    return vec2(0.0);\n#endif",
        "#else\n    return fract(vec2(0.7548776662, 0.5698402910) * f32(frame_count % 4096u));\n#endif",
        RENDER + ["plugin::the_default_keeps_a_history_on_taa_cameras_only"],
        "the noise pattern moves every frame without a history (a still image boils)",
    ),
    (
        "no-history-planned",
        "src/render/plan.rs",
        "            AoTemporal::Accumulate { max_frames } => Some(max_frames),",
        "            AoTemporal::Accumulate { .. } => None,",
        RENDER + ["taa::after_a_cut_a_taa_camera_shows_a_whole_blurred_frame_at_once"],
        "no history runs at all (the cut test must see one start over)",
    ),
    (
        "history-blur-never-narrows",
        "src/render/shaders/blur_bilateral.wgsl",
        "let falloff = min(constants.falloff * f32(max(frames, 1u)), constants.max_falloff);",
        "let falloff = constants.falloff;",
        RENDER + ["taa::a_long_history_narrows_the_blur_after_it"],
        "the bilateral blur after a history stays at its whole width however long the history",
    ),
    (
        "history-blur-narrow-after-a-cut",
        "src/render/shaders/blur_bilateral.wgsl",
        "let falloff = min(constants.falloff * f32(max(frames, 1u)), constants.max_falloff);",
        "let falloff = constants.max_falloff;",
        RENDER + ["taa::after_a_cut_a_taa_camera_shows_a_whole_blurred_frame_at_once"],
        "the bilateral blur after a history is at its narrowest where the history starts over",
    ),
]


def cargo_test(args, log):
    command = ["cargo", "test", "--quiet", "--workspace", "--all-features"] + args
    start = time.time()
    done = subprocess.run(command, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    log.write(f"\n$ {' '.join(command)}\n{done.stdout}")
    log.flush()
    built = "test result:" in done.stdout
    return done.returncode, built, time.time() - start


def table_row(cells):
    return "| " + " | ".join(cells) + " |"


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--only", help="run the mutations whose name contains this text")
    parser.add_argument("--list", action="store_true", help="print the mutations, run nothing")
    parser.add_argument("--log", default="mutations.log", help="cargo's output (default: %(default)s)")
    parser.add_argument("--skip-baseline", action="store_true")
    options = parser.parse_args()
    chosen = [m for m in MUTATIONS if not options.only or options.only in m[0]]
    for name, path, find, _, _, _ in chosen:
        count = Path(path).read_text().count(find)
        if count != 1:
            sys.exit(f"mutations: {name}: the text to replace occurs {count} times in {path}")
    header = [table_row(["mutation", "breaks", "tests that must fail", "result"]),
              table_row(["---", "---", "---", "---"])]
    if options.list:
        print("\n".join(header))
        for name, path, _, _, tests, what in chosen:
            print(table_row([f"`{name}` ({path})", what, ", ".join(tests[tests.index("--") + 1:]), ""]))
        return 0
    with open(options.log, "w") as log:
        if not options.skip_baseline:
            for kind in (LIB, RENDER):
                filters = sorted({t for m in chosen if m[4][: len(kind)] == kind for t in m[4][len(kind):]})
                if filters:
                    code, _, seconds = cargo_test(kind + filters, log)
                    print(f"baseline {' '.join(kind[:-1])}: {'passed' if code == 0 else 'FAILED'} ({seconds:.0f} s)", flush=True)
                    if code != 0:
                        sys.exit("mutations: the named tests fail without any mutation; see " + options.log)
        rows = []
        for name, path, find, replace, tests, what in chosen:
            file = Path(path)
            original = file.read_text()
            try:
                file.write_text(original.replace(find, replace))
                code, built, seconds = cargo_test(tests, log)
            finally:
                file.write_text(original)
            result = "caught" if code != 0 and built else ("survived" if code == 0 else "did not build")
            print(f"{name}: {result} ({seconds:.0f} s)", flush=True)
            rows.append(table_row([f"`{name}` ({path})", what, ", ".join(tests[tests.index("--") + 1:]), result]))
    print()
    print("\n".join(header + rows))
    caught = sum(row.endswith("caught |") for row in rows)
    print(f"\n{caught} of {len(rows)} mutations caught")
    return 0 if caught == len(rows) else 1


if __name__ == "__main__":
    sys.exit(main())
