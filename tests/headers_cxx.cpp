// The public headers compile as C++ (issue 13: extern "C" guards, no C-only
// keywords such as restrict), with every option struct's _INIT macro, and a
// C++ program links and calls the library: its answers equal the C ones
// (the default design validates; every options struct from its _INIT
// macro carries its layout version; the DRFM element force equals the SPEC §6
// reference alpha_z(beta = 0, gamma = 90 deg) = 1.000 zeta, to 5e-4 as the
// SPEC rounds it).  Compiled with -std=c++20 -Wall -Wextra -Werror -pedantic.
#include <sidewind/sidewind.h>

#include <cmath>
#include <cstdio>
#include <cstring>

int main()
{
    int bad = 0;
    if (std::strcmp(sw_version(), SW_VERSION_STRING) != 0) bad |= 1;
    sw_design d;
    sw_design_default(&d);
    if (sw_design_validate(&d) != SW_OK) bad |= 2;
    sw_terrain t;
    sw_terrain_default(&t);
    sw_drfm_params p;
    sw_drfm_params_init(&p, &t);
    double az, ax;
    sw_drfm_alpha(&p, 0.0, 0.5 * 3.14159265358979323846, &az, &ax);
    if (!(std::fabs(az / t.zeta - 1.000) < 5e-4)) bad |= 4;
    sw_model_options mo = SW_MODEL_OPTIONS_INIT;
    sw_mesh_force_options fo = SW_MESH_FORCE_OPTIONS_INIT;
    sw_parts_options po = SW_PARTS_OPTIONS_INIT;
    sw_report_options ro = SW_REPORT_OPTIONS_INIT;
    sw_validate_options vo = SW_VALIDATE_OPTIONS_INIT;
    sw_study_run_options so = SW_STUDY_RUN_OPTIONS_INIT;
    sw_mpm_options mp = SW_MPM_OPTIONS_INIT;
    sw_mpm_material mm = SW_MPM_MATERIAL_INIT;
    sw_cal_options co = SW_CAL_OPTIONS_INIT;
    sw_sweep_options wo = SW_SWEEP_OPTIONS_INIT;
    if (mo.n_phi != 96 || fo.version != SW_MESH_FORCE_OPTIONS_VERSION || vo.model.n_phi != 96 ||
        ro.model.n_psi != mo.n_psi || !(po.tolerance_mm > 0) || so.n_shards != 1 || !(mp.dx > 0) || !(mm.density > 0) ||
        !(co.diameter > 0))
        bad |= 8;
    if (sw_model_options_validate(&mo) != SW_OK) bad |= 16;
    // every options struct carries the version of its layout (libgit2 style)
    if (mo.version != SW_MODEL_OPTIONS_VERSION || po.version != SW_PARTS_OPTIONS_VERSION ||
        vo.version != SW_VALIDATE_OPTIONS_VERSION || vo.model.version != SW_MODEL_OPTIONS_VERSION ||
        ro.version != SW_REPORT_OPTIONS_VERSION || ro.model.version != SW_MODEL_OPTIONS_VERSION || so.version != SW_STUDY_RUN_OPTIONS_VERSION ||
        mp.version != SW_MPM_OPTIONS_VERSION || co.version != SW_CAL_OPTIONS_VERSION ||
        co.mpm.version != SW_MPM_OPTIONS_VERSION || wo.version != SW_SWEEP_OPTIONS_VERSION)
        bad |= 32;
    std::printf("%s\n", bad ? "FAIL" : "1 passed, 0 failed");
    return bad;
}
