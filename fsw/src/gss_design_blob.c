/* The design blob's bytes; see gss_design_blob.h. */
#include "gss_design_blob.h"

#include "gss_linalg.h"

/* Header: magic, format, library version, payload length; the CRC follows the payload. */
#define GSS_DESIGN_HEADER_BYTES 16U
#define GSS_DESIGN_CRC_BYTES 4U
#define GSS_DESIGN_PAYLOAD_BYTES (GSS_FLIGHT_DESIGN_BYTES - GSS_DESIGN_HEADER_BYTES - GSS_DESIGN_CRC_BYTES)
/* The library version the blob names, GSS_VERSION_NUMBER as an unsigned 32-bit value. */
#define GSS_DESIGN_LIBRARY_VERSION                                                                                     \
    (((uint32_t)GSS_VERSION_MAJOR * 10000U) + ((uint32_t)GSS_VERSION_MINOR * 100U) + (uint32_t)GSS_VERSION_PATCH)

/* CRC-32, a byte at a time: entry n of the table is the CRC register after shifting the byte n
 * through the reflected polynomial 0xEDB88320 (eight steps of the bitwise definition; the unit
 * tests check the result against the bitwise form and the published check value). */
uint32_t gss_crc32(const uint8_t *data, size_t len)
{
    static const uint32_t crc_table[256] = {
        0x00000000U, 0x77073096U, 0xEE0E612CU, 0x990951BAU, 0x076DC419U, 0x706AF48FU, 0xE963A535U, 0x9E6495A3U,
        0x0EDB8832U, 0x79DCB8A4U, 0xE0D5E91EU, 0x97D2D988U, 0x09B64C2BU, 0x7EB17CBDU, 0xE7B82D07U, 0x90BF1D91U,
        0x1DB71064U, 0x6AB020F2U, 0xF3B97148U, 0x84BE41DEU, 0x1ADAD47DU, 0x6DDDE4EBU, 0xF4D4B551U, 0x83D385C7U,
        0x136C9856U, 0x646BA8C0U, 0xFD62F97AU, 0x8A65C9ECU, 0x14015C4FU, 0x63066CD9U, 0xFA0F3D63U, 0x8D080DF5U,
        0x3B6E20C8U, 0x4C69105EU, 0xD56041E4U, 0xA2677172U, 0x3C03E4D1U, 0x4B04D447U, 0xD20D85FDU, 0xA50AB56BU,
        0x35B5A8FAU, 0x42B2986CU, 0xDBBBC9D6U, 0xACBCF940U, 0x32D86CE3U, 0x45DF5C75U, 0xDCD60DCFU, 0xABD13D59U,
        0x26D930ACU, 0x51DE003AU, 0xC8D75180U, 0xBFD06116U, 0x21B4F4B5U, 0x56B3C423U, 0xCFBA9599U, 0xB8BDA50FU,
        0x2802B89EU, 0x5F058808U, 0xC60CD9B2U, 0xB10BE924U, 0x2F6F7C87U, 0x58684C11U, 0xC1611DABU, 0xB6662D3DU,
        0x76DC4190U, 0x01DB7106U, 0x98D220BCU, 0xEFD5102AU, 0x71B18589U, 0x06B6B51FU, 0x9FBFE4A5U, 0xE8B8D433U,
        0x7807C9A2U, 0x0F00F934U, 0x9609A88EU, 0xE10E9818U, 0x7F6A0DBBU, 0x086D3D2DU, 0x91646C97U, 0xE6635C01U,
        0x6B6B51F4U, 0x1C6C6162U, 0x856530D8U, 0xF262004EU, 0x6C0695EDU, 0x1B01A57BU, 0x8208F4C1U, 0xF50FC457U,
        0x65B0D9C6U, 0x12B7E950U, 0x8BBEB8EAU, 0xFCB9887CU, 0x62DD1DDFU, 0x15DA2D49U, 0x8CD37CF3U, 0xFBD44C65U,
        0x4DB26158U, 0x3AB551CEU, 0xA3BC0074U, 0xD4BB30E2U, 0x4ADFA541U, 0x3DD895D7U, 0xA4D1C46DU, 0xD3D6F4FBU,
        0x4369E96AU, 0x346ED9FCU, 0xAD678846U, 0xDA60B8D0U, 0x44042D73U, 0x33031DE5U, 0xAA0A4C5FU, 0xDD0D7CC9U,
        0x5005713CU, 0x270241AAU, 0xBE0B1010U, 0xC90C2086U, 0x5768B525U, 0x206F85B3U, 0xB966D409U, 0xCE61E49FU,
        0x5EDEF90EU, 0x29D9C998U, 0xB0D09822U, 0xC7D7A8B4U, 0x59B33D17U, 0x2EB40D81U, 0xB7BD5C3BU, 0xC0BA6CADU,
        0xEDB88320U, 0x9ABFB3B6U, 0x03B6E20CU, 0x74B1D29AU, 0xEAD54739U, 0x9DD277AFU, 0x04DB2615U, 0x73DC1683U,
        0xE3630B12U, 0x94643B84U, 0x0D6D6A3EU, 0x7A6A5AA8U, 0xE40ECF0BU, 0x9309FF9DU, 0x0A00AE27U, 0x7D079EB1U,
        0xF00F9344U, 0x8708A3D2U, 0x1E01F268U, 0x6906C2FEU, 0xF762575DU, 0x806567CBU, 0x196C3671U, 0x6E6B06E7U,
        0xFED41B76U, 0x89D32BE0U, 0x10DA7A5AU, 0x67DD4ACCU, 0xF9B9DF6FU, 0x8EBEEFF9U, 0x17B7BE43U, 0x60B08ED5U,
        0xD6D6A3E8U, 0xA1D1937EU, 0x38D8C2C4U, 0x4FDFF252U, 0xD1BB67F1U, 0xA6BC5767U, 0x3FB506DDU, 0x48B2364BU,
        0xD80D2BDAU, 0xAF0A1B4CU, 0x36034AF6U, 0x41047A60U, 0xDF60EFC3U, 0xA867DF55U, 0x316E8EEFU, 0x4669BE79U,
        0xCB61B38CU, 0xBC66831AU, 0x256FD2A0U, 0x5268E236U, 0xCC0C7795U, 0xBB0B4703U, 0x220216B9U, 0x5505262FU,
        0xC5BA3BBEU, 0xB2BD0B28U, 0x2BB45A92U, 0x5CB36A04U, 0xC2D7FFA7U, 0xB5D0CF31U, 0x2CD99E8BU, 0x5BDEAE1DU,
        0x9B64C2B0U, 0xEC63F226U, 0x756AA39CU, 0x026D930AU, 0x9C0906A9U, 0xEB0E363FU, 0x72076785U, 0x05005713U,
        0x95BF4A82U, 0xE2B87A14U, 0x7BB12BAEU, 0x0CB61B38U, 0x92D28E9BU, 0xE5D5BE0DU, 0x7CDCEFB7U, 0x0BDBDF21U,
        0x86D3D2D4U, 0xF1D4E242U, 0x68DDB3F8U, 0x1FDA836EU, 0x81BE16CDU, 0xF6B9265BU, 0x6FB077E1U, 0x18B74777U,
        0x88085AE6U, 0xFF0F6A70U, 0x66063BCAU, 0x11010B5CU, 0x8F659EFFU, 0xF862AE69U, 0x616BFFD3U, 0x166CCF45U,
        0xA00AE278U, 0xD70DD2EEU, 0x4E048354U, 0x3903B3C2U, 0xA7672661U, 0xD06016F7U, 0x4969474DU, 0x3E6E77DBU,
        0xAED16A4AU, 0xD9D65ADCU, 0x40DF0B66U, 0x37D83BF0U, 0xA9BCAE53U, 0xDEBB9EC5U, 0x47B2CF7FU, 0x30B5FFE9U,
        0xBDBDF21CU, 0xCABAC28AU, 0x53B39330U, 0x24B4A3A6U, 0xBAD03605U, 0xCDD70693U, 0x54DE5729U, 0x23D967BFU,
        0xB3667A2EU, 0xC4614AB8U, 0x5D681B02U, 0x2A6F2B94U, 0xB40BBE37U, 0xC30C8EA1U, 0x5A05DF1BU, 0x2D02EF8DU
    };
    uint32_t crc = 0xFFFFFFFFU;
    size_t i;
    if (data == NULL) {
        return 0U;
    }
    for (i = 0U; i < len; ++i) {
        crc = (crc >> 8U) ^ crc_table[(crc ^ (uint32_t)data[i]) & 0xFFU];
    }
    return crc ^ 0xFFFFFFFFU;
}

static void put_u32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)(v & 0xFFU);
    p[1] = (uint8_t)((v >> 8U) & 0xFFU);
    p[2] = (uint8_t)((v >> 16U) & 0xFFU);
    p[3] = (uint8_t)((v >> 24U) & 0xFFU);
}

static uint32_t get_u32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8U) | ((uint32_t)p[2] << 16U) | ((uint32_t)p[3] << 24U);
}

/* One walk over the design's fields both writes (save) and reads (load) it, so the two cannot
 * disagree on the order. Load also checks each value: finite numbers, counts and flags in
 * range (bad = 1 otherwise). */
typedef struct {
    uint8_t *out;      /* save: the payload */
    const uint8_t *in; /* load: the payload */
    size_t pos;
    int bad;
} design_codec_t;

/* A double's IEEE 754 bits (C99 6.5.2.3: reading another member reinterprets the bytes; a
 * memcpy would be a call here, the library being built freestanding). */
/* cppcheck-suppress misra-c2012-19.2 ; D5 a double's bits for the blob, in C99 */
typedef union {
    double x;
    uint64_t bits;
} f64_bits_t;

static void codec_f64(design_codec_t *c, double *x)
{
    /* cppcheck-suppress misra-c2012-19.2 ; D5 (the union above) */
    f64_bits_t u;
    if (c->out != NULL) {
        u.x = *x;
        put_u32(&c->out[c->pos], (uint32_t)(u.bits & 0xFFFFFFFFU));
        put_u32(&c->out[c->pos + 4U], (uint32_t)(u.bits >> 32U));
    } else {
        u.bits = (uint64_t)get_u32(&c->in[c->pos]) | ((uint64_t)get_u32(&c->in[c->pos + 4U]) << 32U);
        *x = u.x;
        if (!gss_isfinite(u.x)) {
            c->bad = 1;
        }
    }
    c->pos += 8U;
}

static void codec_f64n(design_codec_t *c, double *x, size_t n)
{
    size_t i;
    for (i = 0U; i < n; ++i) {
        codec_f64(c, &x[i]);
    }
}

/* A count in [0, max]. */
static void codec_uint(design_codec_t *c, unsigned int *x, unsigned int max)
{
    if (c->out != NULL) {
        put_u32(&c->out[c->pos], (uint32_t)*x);
    } else {
        const uint32_t v = get_u32(&c->in[c->pos]);
        if (v > (uint32_t)max) {
            c->bad = 1;
        } else {
            *x = (unsigned int)v;
        }
    }
    c->pos += 4U;
}

/* The narrow types below go through a u32 (the destination is read only when saving: on load
 * it may be uninitialized). */
static void codec_ulong(design_codec_t *c, unsigned long *x)
{
    unsigned int v = 0U;
    if (c->out != NULL) {
        if (*x <= (unsigned long)GSS_BOUND_MAX_STEPS) {
            v = (unsigned int)*x;
        } else {
            c->bad = 1; /* not a value init leaves */
        }
    }
    codec_uint(c, &v, (unsigned int)GSS_BOUND_MAX_STEPS);
    if (c->out == NULL) {
        *x = (unsigned long)v;
    }
}

/* A flag, 0 or 1. */
static void codec_flag(design_codec_t *c, int *x)
{
    unsigned int v = 0U;
    if ((c->out != NULL) && (*x != 0)) {
        v = 1U;
    }
    codec_uint(c, &v, 1U);
    if (c->out == NULL) {
        *x = 0;
        if (v != 0U) {
            *x = 1;
        }
    }
}

static void codec_mat3(design_codec_t *c, gss_mat3_t *m)
{
    size_t i;
    for (i = 0U; i < 3U; ++i) {
        codec_f64n(c, m->m[i], 3U);
    }
}

static void codec_mat6(design_codec_t *c, gss_mat6_t *m)
{
    size_t i;
    for (i = 0U; i < 6U; ++i) {
        codec_f64n(c, m->m[i], 6U);
    }
}

static void codec_ctrl_config(design_codec_t *c, gss_ctrl_config_t *k)
{
    codec_f64(c, &k->lambda_deg);
    codec_f64n(c, k->s_per_s, 3U);
    codec_f64(c, &k->tau_s);
    codec_f64(c, &k->alpha);
    codec_f64(c, &k->period_s);
    codec_f64(c, &k->umax_kmps2);
}

static void codec_bound_config(design_codec_t *c, gss_bound_config_t *b)
{
    unsigned int rule = 0U;
    if (c->out != NULL) {
        rule = (unsigned int)b->rule;
    }
    codec_uint(c, &rule, (unsigned int)GSS_BOUND_RULES - 1U);
    if (c->out == NULL) {
        if (rule == 0U) {
            b->rule = GSS_BOUND_PAPER;
        } else if (rule == 1U) {
            b->rule = GSS_BOUND_SCALED_TRACE;
        } else {
            b->rule = GSS_BOUND_NORMALIZED;
        }
    }
    codec_f64(c, &b->rate_weight_radps);
    codec_f64(c, &b->vel_weight);
}

static void codec_sk_config(design_codec_t *c, gss_sk_config_t *k)
{
    unsigned int law = 0U;
    gss_orbit_model_t *m = &k->model;
    size_t i;
    if ((c->out != NULL) && (k->law == GSS_LAW_BOX)) {
        law = 1U;
    }
    codec_uint(c, &law, 1U);
    if (c->out == NULL) {
        k->law = (law == 1U) ? GSS_LAW_BOX : GSS_LAW_PAPER;
    }
    codec_f64(c, &m->gm_km3ps2);
    codec_f64(c, &m->radius_km);
    codec_uint(c, &m->degree, GSS_FIELD_MAX_DEGREE);
    for (i = 0U; i <= GSS_FIELD_MAX_DEGREE; ++i) {
        codec_f64n(c, m->c[i], GSS_FIELD_MAX_DEGREE + 1U);
        codec_f64n(c, m->s[i], GSS_FIELD_MAX_DEGREE + 1U);
    }
    codec_f64(c, &m->rate_radps);
    codec_f64(c, &m->theta0_rad);
    codec_f64(c, &m->jd0_tt);
    codec_flag(c, &m->sun);
    codec_flag(c, &m->moon);
    codec_f64(c, &m->srp_k_km3ps2);
    codec_f64(c, &k->box_lon_deg);
    codec_f64(c, &k->box_lat_deg);
    codec_f64(c, &k->plan_fraction);
    codec_f64(c, &k->ecc_radius);
    codec_f64(c, &k->ecc_tolerance);
    codec_f64(c, &k->lon_window_deg);
    codec_f64(c, &k->incl_cycle_days);
    codec_f64(c, &k->incl_max_deg);
    codec_f64(c, &k->lon_accel_radps2);
}

/* Every field gss_flight_init sets before start_safe, in one fixed order, except what
 * gss_budget_derive_reach and gss_budget_derive_q compute from the rest (the load calls them). */
static void codec_design(design_codec_t *c, gss_flight_t *f)
{
    gss_flight_config_t *cfg = &f->cfg;
    gss_ctrl_t *k = &f->ctrl;
    gss_bound_design_t *d = &f->design;
    gss_sk_t *sk = &f->sk;
    size_t i;
    codec_ctrl_config(c, &cfg->ctrl);
    codec_bound_config(c, &cfg->bound);
    codec_f64(c, &cfg->q_kmps2);
    codec_f64(c, &cfg->nav_pos_err_km);
    codec_f64(c, &cfg->nav_vel_err_kmps);
    codec_f64(c, &cfg->max_dev_pos_km);
    codec_f64(c, &cfg->max_dev_vel_kmps);
    codec_f64(c, &cfg->max_fix_age_s);
    codec_uint(c, &cfg->max_propagated_cycles, GSS_FLIGHT_MAX_PROPAGATED);
    codec_uint(c, &cfg->safe_exit_good_cycles, 0xFFFFFFFFU);
    codec_f64(c, &cfg->q_adapt_max);
    codec_uint(c, &cfg->adapt_window_cycles, 0xFFFFFFFFU);
    codec_sk_config(c, &cfg->sk);
    /* the controller and its model (gss_ctrl_init; its copy of the configuration is cfg.ctrl's) */
    codec_f64(c, &k->model.mu_km3ps2);
    codec_f64(c, &k->model.rate_radps);
    codec_f64(c, &k->model.r_s_km);
    codec_f64(c, &k->model.lambda_deg);
    codec_f64n(c, k->model.r_station_km.v, 3U);
    codec_mat3(c, &k->model.a_tilde);
    codec_mat3(c, &k->model.a_under);
    codec_mat6(c, &k->model.a);
    for (i = 0U; i < 3U; ++i) {
        codec_f64n(c, k->model.b_t.m[i], 6U);
        codec_f64n(c, k->k.m[i], 6U);
    }
    codec_mat6(c, &k->a_c);
    codec_mat6(c, &k->e_at);
    codec_mat6(c, &k->int_e_as);
    codec_mat6(c, &k->phi);
    codec_f64(c, &k->spectral_radius);
    codec_flag(c, &k->ready);
    /* the bound design (gss_bound_design) */
    codec_bound_config(c, &d->cfg);
    codec_f64(c, &d->q_eff_kmps2);
    codec_f64(c, &d->period_s);
    codec_mat6(c, &d->phi);
    codec_mat6(c, &d->q_d);
    for (i = 0U; i < GSS_BOUND_OUTPUTS; ++i) {
        codec_f64n(c, d->out_dir[i].v, 6U);
        codec_mat6(c, &d->tight_limit[i]);
    }
    codec_f64n(c, d->tight_support, GSS_BOUND_OUTPUTS);
    for (i = 0U; i < (size_t)GSS_BOUND_RULES; ++i) {
        codec_f64n(c, d->weight[i], 6U);
        codec_mat6(c, &d->limit[i]);
        codec_ulong(c, &d->limit_steps[i]);
    }
    codec_f64n(c, d->qd_trace, GSS_BOUND_RULES);
    codec_f64n(c, d->limit_trace, GSS_BOUND_RULES);
    codec_ulong(c, &d->tight_steps);
    codec_f64(c, &d->tail_eps_max);
    codec_f64(c, &d->r_s_km);
    codec_flag(c, &d->ready);
    codec_mat6(c, &f->lyap_p);
    /* the fix-age term of q_eff (a Gramian: the other terms are derived again on load) */
    codec_f64(c, &f->q_age_kmps2);
    /* box keeping (gss_law_init; zeros under the paper's law; its configuration is cfg.sk's) */
    codec_f64n(c, sk->r_station_km, 3U);
    codec_f64(c, &sk->r_s_km);
    codec_f64(c, &sk->lambda_rad);
    codec_f64(c, &sk->cos_lambda);
    codec_f64(c, &sk->sin_lambda);
    codec_f64(c, &sk->lon_accel_radps2);
    codec_f64(c, &sk->plan_umax_kmps2);
    codec_f64n(c, sk->incl_dir, 2U);
    codec_f64(c, &sk->incl_cross_centre);
}

gss_status_t gss_blob_write(const gss_flight_t *f, uint8_t *blob)
{
    design_codec_t c = { NULL, NULL, 0U, 0 };
    gss_flight_t *src;
    /* The save walk only reads the fields: one walk serves both directions, so that the order
     * of the fields cannot differ between export and load. */
    /* cppcheck-suppress misra-c2012-11.8 ; D4 the save walk does not write through src */
    src = (gss_flight_t *)f;
    blob[0] = (uint8_t)'G';
    blob[1] = (uint8_t)'S';
    blob[2] = (uint8_t)'S';
    blob[3] = (uint8_t)'D';
    put_u32(&blob[4], GSS_FLIGHT_DESIGN_FORMAT);
    put_u32(&blob[8], GSS_DESIGN_LIBRARY_VERSION);
    put_u32(&blob[12], GSS_DESIGN_PAYLOAD_BYTES);
    c.out = &blob[GSS_DESIGN_HEADER_BYTES];
    codec_design(&c, src);
    if ((c.pos != GSS_DESIGN_PAYLOAD_BYTES) || (c.bad != 0)) {
        return GSS_EBADARG; /* internal: the walk and GSS_FLIGHT_DESIGN_BYTES disagree (a unit test checks) */
    }
    put_u32(&blob[GSS_FLIGHT_DESIGN_BYTES - GSS_DESIGN_CRC_BYTES],
            gss_crc32(blob, GSS_FLIGHT_DESIGN_BYTES - GSS_DESIGN_CRC_BYTES));
    return GSS_OK;
}

gss_status_t gss_blob_read(gss_flight_t *f, const uint8_t *blob, size_t len)
{
    design_codec_t c = { NULL, NULL, 0U, 0 };
    if ((len != (size_t)GSS_FLIGHT_DESIGN_BYTES) || (blob[0] != (uint8_t)'G') || (blob[1] != (uint8_t)'S') ||
        (blob[2] != (uint8_t)'S') || (blob[3] != (uint8_t)'D') || (get_u32(&blob[4]) != GSS_FLIGHT_DESIGN_FORMAT) ||
        (get_u32(&blob[8]) != GSS_DESIGN_LIBRARY_VERSION) || (get_u32(&blob[12]) != GSS_DESIGN_PAYLOAD_BYTES) ||
        (get_u32(&blob[GSS_FLIGHT_DESIGN_BYTES - GSS_DESIGN_CRC_BYTES]) !=
         gss_crc32(blob, GSS_FLIGHT_DESIGN_BYTES - GSS_DESIGN_CRC_BYTES))) {
        return GSS_EDESIGN;
    }
    c.in = &blob[GSS_DESIGN_HEADER_BYTES];
    codec_design(&c, f);
    if (c.bad != 0) {
        return GSS_EDESIGN;
    }
    f->ctrl.cfg = f->cfg.ctrl; /* the copy gss_ctrl_init keeps */
    return GSS_OK;
}

/* The design's own invariants, beyond its configuration's ranges: the ready flags, rho(Phi)
 * < 1, the bound design made for this configuration and for the q_eff derived again from it
 * (an edit of q, the navigation errors, the region or the gains changes that q_eff), and the
 * fix-age term present exactly when fix ages are allowed. What the design itself computes (Phi,
 * the limit shapes, P) only the CRC protects. */
int gss_blob_consistent(const gss_flight_t *f)
{
    const gss_bound_config_t *b = &f->cfg.bound;
    int ok = 1;
    if ((f->ctrl.ready != 1) || (f->design.ready != 1) || !(f->ctrl.spectral_radius < 1.0) ||
        !(f->ctrl.spectral_radius >= 0.0) || (f->ctrl.model.lambda_deg != f->cfg.ctrl.lambda_deg) ||
        (f->design.cfg.rule != b->rule) || (f->design.cfg.vel_weight != b->vel_weight) ||
        ((b->rate_weight_radps > 0.0) && (f->design.cfg.rate_weight_radps != b->rate_weight_radps)) ||
        (f->design.period_s != f->cfg.ctrl.period_s) || (f->design.r_s_km != f->ctrl.model.r_s_km) ||
        (f->design.q_eff_kmps2 != f->q_eff_kmps2) || !(f->q_age_kmps2 >= 0.0) ||
        ((f->cfg.max_fix_age_s > 0.0) != (f->q_age_kmps2 > 0.0))) {
        ok = 0;
    }
    return ok;
}
