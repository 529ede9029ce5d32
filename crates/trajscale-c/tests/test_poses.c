/* Poses from C: a URDF robot's frame pose and 6 x dof Jacobian (against finite differences of
 * the pose), the pose error's two parts for a tilt about the tool point, and an angular speed
 * cap that the reference never exceeds; NULL and size errors. */
#include <stdlib.h>
#include <string.h>

#include "check.h"

#define UR5_URDF "../../../python/trajscale/data/robots/ur5.urdf"

static char *read_file(const char *path) {
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    fseek(f, 0, SEEK_END);
    long n = ftell(f);
    fseek(f, 0, SEEK_SET);
    char *text = malloc((size_t)n + 1);
    if (text && fread(text, 1, (size_t)n, f) != (size_t)n) {
        free(text);
        text = NULL;
    }
    if (text) text[n] = '\0';
    fclose(f);
    return text;
}

static TsMultibody *ur5(void) {
    char *xml = read_file(UR5_URDF);
    CHECK(xml != NULL);
    TsMultibody *h = NULL;
    if (xml) CHECK_CODE(ts_multibody_from_urdf(xml, &h), TS_OK);
    free(xml);
    return h;
}

/* The angle of the rotation a^T b (row-major 3 x 3) [rad]. */
static double angle_between(const double *a, const double *b) {
    double trace = 0.0;
    for (int k = 0; k < 3; ++k)
        for (int i = 0; i < 3; ++i) trace += a[3 * i + k] * b[3 * i + k];
    double c = 0.5 * (trace - 1.0);
    return acos(c > 1.0 ? 1.0 : (c < -1.0 ? -1.0 : c));
}

static void test_jacobian_is_the_derivative_of_the_pose(void) {
    TsMultibody *h = ur5();
    size_t dof = 0;
    CHECK_CODE(ts_multibody_dof(h, &dof), TS_OK);
    CHECK(dof == 6);
    const double q[6] = {0.3, -1.2, 1.5, -1.9, -1.6, 0.4}, offset[3] = {0.01, 0.02, 0.1};
    double jac[36], p[3], r[9];
    CHECK_CODE(ts_multibody_frame_jacobian(h, "tool0", q, 6, offset, jac, 36), TS_OK);
    CHECK_CODE(ts_multibody_frame_pose(h, "tool0", q, 6, offset, p, r), TS_OK);
    for (int k = 0; k < 6; ++k) {
        double qa[6], qb[6], pa[3], pb[3], ra[9], rb[9];
        const double step = 1e-6;
        memcpy(qa, q, sizeof q);
        memcpy(qb, q, sizeof q);
        qa[k] -= step;
        qb[k] += step;
        ts_multibody_frame_pose(h, "tool0", qa, 6, offset, pa, ra);
        ts_multibody_frame_pose(h, "tool0", qb, 6, offset, pb, rb);
        for (int i = 0; i < 3; ++i) CHECK_NEAR(jac[6 * i + k], (pb[i] - pa[i]) / (2 * step), 1e-7);
        /* omega^ = dR/dq R^T: its (2,1), (0,2), (1,0) entries. */
        const int rows[3][2] = {{2, 1}, {0, 2}, {1, 0}};
        for (int i = 0; i < 3; ++i) {
            double w = 0.0;
            for (int m = 0; m < 3; ++m)
                w += (rb[3 * rows[i][0] + m] - ra[3 * rows[i][0] + m]) / (2 * step) * r[3 * rows[i][1] + m];
            CHECK_NEAR(jac[6 * (i + 3) + k], w, 1e-7);
        }
    }
    CHECK_CODE(ts_multibody_frame_jacobian(h, "tool0", q, 6, offset, jac, 18), TS_ERR_SIZE_MISMATCH);
    CHECK_CODE(ts_multibody_frame_pose(h, "nose", q, 6, offset, p, r), TS_ERR_INVALID_CONFIG);
    CHECK(strstr(ts_last_error_message(), "nose") != NULL);
    CHECK_CODE(ts_multibody_frame_pose(h, "tool0", q, 6, offset, NULL, r), TS_ERR_NULL);
    CHECK_CODE(ts_multibody_from_urdf("<robot>", NULL), TS_ERR_NULL);
    TsMultibody *bad = (TsMultibody *)1;
    CHECK_CODE(ts_multibody_from_urdf("<robot", &bad), TS_ERR_INVALID_CONFIG);
    CHECK(bad == NULL);
    ts_multibody_free(h);
}

/* The last joint turns the tool about its own point: only the pose error sees it. */
static void test_a_tilt_is_seen_by_the_pose_error(void) {
    TsMultibody *h = ur5();
    const double zero[3] = {0.0, 0.0, 0.0};
    TsPoseMap *map = NULL;
    CHECK_CODE(ts_pose_map_new(h, "tool0", zero, 1.0, TS_POSE_COMBINE_NORM, &map), TS_OK);
    ts_multibody_free(h); /* the map keeps the model */
    double q[6] = {0.3, -1.2, 1.5, -1.9, -1.6, 0.4}, a[12], b[12];
    ts_pose_map_point(q, 6, a, 12, map);
    q[5] += 0.02;
    ts_pose_map_point(q, 6, b, 12, map);
    double position = NAN, angle = NAN, distance = NAN;
    CHECK_CODE(ts_pose_map_error(map, a, b, 12, &position, &angle, &distance), TS_OK);
    CHECK(position < 1e-12);
    CHECK_NEAR(angle, 0.02, 1e-12);
    /* 1 mm per degree: 0.02 rad counts as 1.146 mm. */
    CHECK_NEAR(distance, 1e-3 * 0.02 * 180.0 / acos(-1.0), 1e-12);
    CHECK_CODE(ts_pose_map_error(map, a, b, 9, &position, &angle, &distance), TS_ERR_SIZE_MISMATCH);
    ts_pose_map_point(q, 5, b, 12, map); /* wrong dof: NaN, not a crash */
    CHECK(isnan(b[0]));
    ts_pose_map_free(map);
    TsPoseMap *none = NULL;
    CHECK_CODE(ts_pose_map_new(NULL, "tool0", zero, 1.0, TS_POSE_COMBINE_NORM, &none), TS_ERR_NULL);
}

/* A tracking scaler whose error is the pose error: a tilt of the measured tool about its own point
 * is 1.146 mm at 1 mm per degree, 114.6 % of 1 mm. */
static void test_tracking_with_the_pose_error(void) {
    TsMultibody *h = ur5();
    const double zero[3] = {0.0, 0.0, 0.0};
    TsPoseMap *map = NULL;
    CHECK_CODE(ts_pose_map_new(h, "tool0", zero, 1.0, TS_POSE_COMBINE_NORM, &map), TS_OK);
    const double times[2] = {0.0, 1.0};
    const double points[12] = {0.3, -1.2, 1.5, -1.9, -1.6, 0.4, 0.3, -1.2, 1.5, -1.9, -1.6, 0.6};
    TsScalerConfig cfg = ts_scaler_config_default(1.0, 0.05, ts_policy_semi_constant(50.0, 200.0, 1.1, 0.8));
    cfg.initial_check = true;
    TsNearestConfig near = ts_nearest_config_default();
    TsTrackingScaler *t = NULL;
    CHECK_CODE(ts_tracking_new_spline_pose(times, points, 2, 5, TS_BOUNDARY_CLAMPED, &cfg, map, 0.001, &near, &t),
               TS_ERR_SIZE_MISMATCH);
    CHECK_CODE(ts_tracking_new_spline_pose(times, points, 2, 6, TS_BOUNDARY_CLAMPED, &cfg, map, 0.001, &near, &t),
               TS_OK);
    ts_pose_map_free(map); /* copied */
    double q[6] = {0.3, -1.2, 1.5, -1.9, -1.6, 0.42}, q_ref[6], dq_ref[6], ddq_ref[6], e = NAN;
    TsTick tick;
    CHECK_CODE(ts_tracking_update(t, 0.0, q, 6, q_ref, dq_ref, ddq_ref, 6, &tick), TS_WORKING);
    CHECK_CODE(ts_tracking_error(t, &e), TS_OK);
    CHECK_NEAR(e, 100.0 * 0.02 * 180.0 / acos(-1.0), 1e-9);
    ts_tracking_free(t);
    ts_multibody_free(h);
}

/* Wrist 3 turns by 2 rad in 2 s along a joint spline; the scaler speeds up (perfect tracking)
 * and the angular cap of 0.5 rad/s must hold the tool's angular speed, measured from successive
 * frame rotations. */
static void test_angular_speed_cap_holds(void) {
    TsMultibody *h = ur5();
    TsFrameRotation *rotation = NULL;
    CHECK_CODE(ts_frame_rotation_new(h, "tool0", &rotation), TS_OK);
    const double times[3] = {0.0, 1.0, 2.0};
    const double points[18] = {0.3, -1.2, 1.5, -1.9, -1.6, 0.0, 0.3, -1.2, 1.5, -1.9, -1.6, 1.0,
                               0.3, -1.2, 1.5, -1.9, -1.6, 2.0};
    TsScalerConfig cfg = governed_config_with(2.0, ts_policy_semi_constant(0.5, 10.0, 2.0, 0.77));
    TsNearestConfig near = ts_nearest_config_default();
    TsTrackingScaler *t = NULL;
    CHECK_CODE(ts_tracking_new_spline(times, points, 3, 6, TS_BOUNDARY_CLAMPED, &cfg, 0.1, &near, &t), TS_OK);
    TsCapsConfig caps = ts_caps_config_default();
    caps.tool_angular_speed = 0.5;
    CHECK_CODE(ts_tracking_set_caps(t, &caps), TS_ERR_NULL);
    caps.rotation_map = ts_frame_rotation_point;
    caps.rotation_map_user = rotation;
    caps.cells = 400;
    CHECK_CODE(ts_tracking_set_caps(t, &caps), TS_OK);
    double q_ref[6] = {0.3, -1.2, 1.5, -1.9, -1.6, 0.0}, dq_ref[6], ddq_ref[6], last[9], now[9], p[3];
    const double zero[3] = {0.0, 0.0, 0.0};
    ts_multibody_frame_pose(h, "tool0", q_ref, 6, zero, p, last);
    double fastest = 0.0;
    TsTick tick;
    TsStatus code = TS_WORKING;
    for (int k = 1; k <= 60000 && code == TS_WORKING; ++k) {
        double q[6];
        memcpy(q, q_ref, sizeof q);
        code = ts_tracking_update(t, k * 1e-3, q, 6, q_ref, dq_ref, ddq_ref, 6, &tick);
        ts_multibody_frame_pose(h, "tool0", q_ref, 6, zero, p, now);
        const double speed = angle_between(last, now) / 1e-3;
        if (speed > fastest) fastest = speed;
        memcpy(last, now, sizeof now);
    }
    CHECK_CODE(code, TS_FINISHED);
    CHECK(fastest <= 0.5 * (1 + 1e-6));
    CHECK(fastest > 0.45);
    ts_tracking_free(t);
    ts_frame_rotation_free(rotation);
    ts_multibody_free(h);
}

int main(void) {
    const Test tests[] = {
        {"frame Jacobian is the pose's derivative", test_jacobian_is_the_derivative_of_the_pose},
        {"a tilt is seen by the pose error", test_a_tilt_is_seen_by_the_pose_error},
        {"tracking with the pose error", test_tracking_with_the_pose_error},
        {"angular speed cap holds", test_angular_speed_cap_holds},
    };
    return RUN_TESTS(tests);
}
