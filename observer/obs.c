/* obs.c — extended Kalman filter for the chamber pressures (obs.h). */
#include "observer/obs.h"

#include <errno.h>
#include <math.h>
#include <string.h>

#include "model/integrate.h"

#define N OBS_NX

/* Bounds the state is kept in so that the model can always be evaluated:
 * pressures must stay positive, and a lift far outside the rig's travel is
 * a diverged estimate, not physics. */
#define OBS_X_MIN  (-2e-3)
#define OBS_X_MAX  (5e-2)
#define OBS_V_MAX  (20.0)
#define OBS_P_MIN  (0.3 * MODEL_PA)
#define OBS_P_SPAN (3.0 * MODEL_PA) /* above the larger supply */
#define OBS_TH_MIN (0.3)
#define OBS_TH_MAX (3.0)
#define OBS_SHUT   (1.02) /* supply ratio below which no air flows to measure */

int obs_cfg_default(struct obs_cfg *cfg, const struct model_params *rig, double fs,
		    unsigned chan_mask)
{
	if (!cfg || !rig)
		return -EINVAL;
	memset(cfg, 0, sizeof(*cfg));
	cfg->model = *rig;
	cfg->fs = fs;
	cfg->chan_mask = chan_mask;
	/* The accelerometer's own noise is ~0.5 m/s^2; the rest is the model's
	 * force error at +-15 % parameters, which is seen as measurement noise
	 * too (docs/observer.md, tuning). */
	cfg->sigma_acc = 3.0;
	cfg->q_v = 2.0;
	cfg->q_p = 1.0e5;
	cfg->q_th = 0.1;
	cfg->q_thm = 0.5;
	cfg->v0_th = 0.1;
	cfg->rel_err = 0.15;
	cfg->p0_c = 0.04;
	cfg->tau_f = 1e-2;
	cfg->q_c = 0.0;
	cfg->gate = 49.0; /* 7 sigma */
	cfg->chi2_max = 400.0;
	cfg->chi2_tau = 0.2;
	cfg->gated_max = (unsigned)(0.05 * fs); /* 50 ms of rejected samples */
	const double p0[N] = { 2e-3, 0.3, 2e-3, 0.3, 1.0e5, 1.0e5, 0.15, 0.15 };
	const double fl[N] = { 1e-7, 1e-5, 1e-7, 1e-5, 5.0, 5.0, 1e-4, 1e-4 };
	const double ce[N] = { 2e-2, 3.0, 2e-2, 3.0, 3.0e5, 3.0e5, 0.5, 0.5 };
	for (int i = 0; i < N; i++) {
		cfg->p0_sd[i] = p0[i];
		if (i >= OBS_TH1 && !(chan_mask & (1u << (i - OBS_TH1))))
			cfg->p0_sd[i] = fl[i];
		if (i == OBS_TH1 && (chan_mask & 3u) == 2u)
			cfg->p0_sd[i] = cfg->p0_c;
		cfg->floor_sd[i] = fl[i];
		cfg->ceil_sd[i] = ce[i];
		cfg->blow_sd[i] = 100.0 * ce[i];
	}
	return 0;
}

void obs_reinit_state(const double u[MODEL_NU], double x[MODEL_NX])
{
	model_rest_state(x);
	for (int j = 0; j < 2; j++)
		x[MODEL_PK1 + j] = 0.5 * (MODEL_PA + fmax(u[j], MODEL_PA));
}

static void set_p0(struct obs *o)
{
	memset(o->P, 0, sizeof(o->P));
	for (int i = 0; i < N; i++)
		o->P[i][i] = o->cfg.p0_sd[i] * o->cfg.p0_sd[i];
}

int obs_reset(struct obs *o, const double x[MODEL_NX])
{
	double x0[MODEL_NX];
	if (!o)
		return -EINVAL;
	if (!x) {
		obs_reinit_state(o->u, x0);
		x = x0;
	}
	for (int i = 0; i < MODEL_NX; i++)
		if (!isfinite(x[i]))
			return -EINVAL;
	memcpy(o->s, x, sizeof(double) * MODEL_NX);
	o->s[OBS_TH1] = o->s[OBS_TH2] = 1.0;
	memcpy(o->good, x, sizeof(o->good));
	set_p0(o);
	o->nis = 1.0;
	o->a_valid = 0;
	o->gated_run = 0;
	o->pend_mask = 0;
	return 0;
}

int obs_init(struct obs *o, const struct obs_cfg *cfg)
{
	if (!o || !cfg || !(cfg->fs >= 500.0 && cfg->fs <= 20000.0) ||
	    (cfg->chan_mask & ~3u) != 0 || !(cfg->sigma_acc > 0.0) || !(cfg->gate > 0.0) ||
	    !(cfg->chi2_tau > 0.0))
		return -EINVAL;
	for (int i = 0; i < N; i++)
		if (!(cfg->floor_sd[i] > 0.0 && cfg->floor_sd[i] < cfg->ceil_sd[i] &&
		      cfg->ceil_sd[i] <= cfg->blow_sd[i] && cfg->p0_sd[i] >= 0.0))
			return -EINVAL;
	memset(o, 0, sizeof(*o));
	o->cfg = *cfg;
	o->pm = cfg->model;
	o->T = 1.0 / cfg->fs;
	o->nsub = (unsigned)ceil(o->T / INTEG_RT_STEP - 1e-9);
	if (o->nsub < 1)
		o->nsub = 1;
	if (o->nsub > OBS_NSUB)
		return -EINVAL;
	o->h = o->T / o->nsub;
	o->nis_alpha = 1.0 / (cfg->chi2_tau * cfg->fs);
	o->u[0] = o->u[1] = MODEL_PA;
	return obs_reset(o, NULL);
}

int obs_set_supply(struct obs *o, unsigned j, double p_abs)
{
	if (!o || j > 1)
		return -EINVAL;
	if (!isfinite(p_abs) || p_abs > 20.0 * MODEL_PA) {
		o->faults |= OBS_FAULT_INPUT;
		return -EINVAL;
	}
	/* Below atmospheric the regulator vents: the chamber sees Pa. */
	o->u[j] = fmax(p_abs, MODEL_PA);
	return 0;
}

int obs_set_supply_gauge(struct obs *o, unsigned j, double p_gauge)
{
	return obs_set_supply(o, j, p_gauge + MODEL_PA);
}

/* ---- model with the disturbance states ---------------------------------- */

/* Element 1 without accelerometer (element 2 with one): its exhaust scale
 * would be frozen, so the slot of th1 carries a spring-rate scale g1 of
 * element 1 instead (c1 g1: the spring and its preload c1 lt1, the largest
 * mechanical term pk1 is read against through the link). */
static int spring_mode(const struct obs *o)
{
	return (o->cfg.chan_mask & 3u) == 2u;
}

/* The observer's model with exhaust scales th1, th2: the gap area of
 * chamber j is th_j min(2 pi rs x, pi rx^2), written into pm (the scratch
 * copy o->pm, or obs_get's own) as rs_j th_j and rx_j sqrt(th_j).  In spring_mode chamber 1's
 * exhaust is unscaled and its spring rate is c1 g1. */
static void scaled_params(const struct obs *o, const double *s, struct model_params *pm)
{
	if (spring_mode(o))
		pm->ch[0].c = o->cfg.model.ch[0].c * s[OBS_TH1];
	for (int j = 0; j < 2; j++) {
		double th = j == 0 && spring_mode(o) ? 1.0 : s[OBS_TH1 + j];
		pm->ch[j].rs = o->cfg.model.ch[j].rs * th;
		pm->ch[j].rx = o->cfg.model.ch[j].rx * sqrt(th);
	}
}

static void set_scales(struct obs *o, const double *s)
{
	scaled_params(o, s, &o->pm);
}

static int rhs(double t, const double *x, double *dx, void *ctx)
{
	const struct obs *o = ctx;
	return model_deriv(&o->pm, t, x, o->u, dx);
}

static void clamp_state(const struct obs *o, double *s)
{
	for (int j = 0; j < 2; j++) {
		s[2 * j] = fmin(fmax(s[2 * j], OBS_X_MIN), OBS_X_MAX);
		s[2 * j + 1] = fmin(fmax(s[2 * j + 1], -OBS_V_MAX), OBS_V_MAX);
		double pmax = fmax(o->u[0], o->u[1]) + OBS_P_SPAN;
		s[MODEL_PK1 + j] = fmin(fmax(s[MODEL_PK1 + j], OBS_P_MIN), pmax);
		s[OBS_TH1 + j] = fmin(fmax(s[OBS_TH1 + j], OBS_TH_MIN), OBS_TH_MAX);
	}
	if (spring_mode(o)) /* a spring within 40 % of its nominal rate */
		s[OBS_TH1] = fmin(fmax(s[OBS_TH1], 0.6), 1.4);
}

/* The mechanical rows of the Jacobian, analytic: linear in every state
 * except through the seat force, whose active branch is taken from the
 * state (the branch the estimate is on). */
static void mech_rows(const struct obs *o, const struct model_params *p, const double *s,
		      double A[N][N])
{
	for (int j = 0; j < 2; j++) {
		const struct model_chamber *c = &p->ch[j];
		int ix = 2 * j, iv = 2 * j + 1, io = 2 * (1 - j), iov = io + 1;
		double x = s[ix], v = s[iv];
		int act = x < 0.0 && -p->kc * x - p->cc * v > 0.0;
		A[ix][iv] = 1.0;
		A[iv][ix] = (-c->c - p->c3 - (act ? p->kc : 0.0)) / c->m;
		A[iv][iv] = (-c->k - p->k3 - (act ? p->cc : 0.0)) / c->m;
		A[iv][io] = p->c3 / c->m;
		A[iv][iov] = p->k3 / c->m;
		A[iv][MODEL_PK1 + j] = M_PI * c->rk * c->rk / c->m;
	}
	if (spring_mode(o)) {
		const struct model_chamber *c = &o->cfg.model.ch[0];
		A[MODEL_V1][OBS_TH1] = -c->c * (s[MODEL_X1] + c->lt) / c->m;
	}
}

/* Jacobian A = df/ds at s, and f(s) itself (f[1], f[3] are the predicted
 * accelerations).  The mechanical rows are analytic: they are linear in
 * every state except through the seat force, whose active branch is taken
 * from the state (the branch the estimate is on).  The pressure rows are
 * forward differences; chamber j's dpk/dt depends only on (x_j, v_j, pk_j),
 * so one perturbation of x1 and x2 together (and of v, of pk) gives both
 * chambers' columns: three extra model evaluations instead of six. */
static int jacobian(struct obs *o, const double *s, double A[N][N], double f[MODEL_NX])
{
	const struct model_params *p = &o->pm;
	double fp[MODEL_NX], sp[N];
	set_scales(o, s);
	int rc = model_deriv(p, o->t, s, o->u, f);
	if (rc < 0)
		return rc;
	memset(A, 0, sizeof(double) * N * N);
	mech_rows(o, p, s, A);
	static const double dl[3] = { 1e-7, 1e-5, 1.0 }; /* x [m], v [m/s], pk [Pa] */
	for (int k = 0; k < 3; k++) {
		memcpy(sp, s, sizeof(sp));
		int i0 = k < 2 ? k : MODEL_PK1, i1 = k < 2 ? k + 2 : MODEL_PK2;
		sp[i0] += dl[k];
		sp[i1] += dl[k];
		if ((rc = model_deriv(p, o->t, sp, o->u, fp)) < 0)
			return rc;
		A[MODEL_PK1][i0] = (fp[MODEL_PK1] - f[MODEL_PK1]) / dl[k];
		A[MODEL_PK2][i1] = (fp[MODEL_PK2] - f[MODEL_PK2]) / dl[k];
	}
	/* The exhaust scales: both at once, each only acts on its chamber. */
	const double dth = 1e-4;
	memcpy(sp, s, sizeof(sp));
	sp[OBS_TH1] += dth;
	sp[OBS_TH2] += dth;
	set_scales(o, sp);
	rc = model_deriv(p, o->t, s, o->u, fp);
	set_scales(o, s);
	if (rc < 0)
		return rc;
	if (!spring_mode(o))
		A[MODEL_PK1][OBS_TH1] = (fp[MODEL_PK1] - f[MODEL_PK1]) / dth;
	A[MODEL_PK2][OBS_TH2] = (fp[MODEL_PK2] - f[MODEL_PK2]) / dth;
	return 0;
}

/* A sparse matrix by rows, its non-zeros only, in column order.  The
 * covariance step's F = I + A dt + (A dt)^2 / 2 has about 20 (A) and 30
 * (F) of 64 entries non-zero; dense, its three products were a fifth of
 * the whole filter's instructions (callgrind, obs-score --bench).  Skipping
 * a zero term of a sum in column order adds exactly nothing, so these
 * products are bit for bit the dense ones. */
struct sparse_rows {
	unsigned n[N];
	unsigned k[N][N];
	double a[N][N];
};

static void sparse_of(struct sparse_rows *sp, double M[N][N])
{
	for (int i = 0; i < N; i++) {
		sp->n[i] = 0;
		for (int k = 0; k < N; k++)
			if (M[i][k] != 0.0) {
				sp->k[i][sp->n[i]] = (unsigned)k;
				sp->a[i][sp->n[i]++] = M[i][k];
			}
	}
}

/* C = S B; each C[i][j] summed over k in order, as the dense loop does. */
static void sparse_mul(double C[N][N], const struct sparse_rows *sp, double B[N][N])
{
	for (int i = 0; i < N; i++) {
		double r[N] = { 0 };
		for (unsigned q = 0; q < sp->n[i]; q++) {
			double a = sp->a[i][q];
			const double *b = B[sp->k[i][q]];
			for (int j = 0; j < N; j++)
				r[j] += a * b[j];
		}
		memcpy(C[i], r, sizeof(r));
	}
}

/* Symmetrise, then keep every variance in [floor, ceil]: a variance above
 * its ceiling scales its row and column (stays positive semi-definite), one
 * below its floor is raised on the diagonal only (adds information-free
 * uncertainty).  Returns OBS_FAULT_* bits for the health check. */
static uint32_t condition_p(const struct obs *o, double P[N][N])
{
	uint32_t bad = 0;
	for (int i = 0; i < N; i++)
		for (int j = i + 1; j < N; j++) {
			double m = 0.5 * (P[i][j] + P[j][i]);
			P[i][j] = P[j][i] = m;
		}
	for (int i = 0; i < N; i++) {
		double d = P[i][i], fl = o->cfg.floor_sd[i], ce = o->cfg.ceil_sd[i];
		if (!isfinite(d))
			return OBS_FAULT_NAN;
		if (d > o->cfg.blow_sd[i] * o->cfg.blow_sd[i])
			bad |= OBS_FAULT_COV;
		if (d > ce * ce) {
			double k = ce / sqrt(d);
			for (int j = 0; j < N; j++) {
				P[i][j] *= k;
				P[j][i] *= k;
			}
		} else if (d < fl * fl) {
			P[i][i] = fl * fl;
		}
	}
	return bad;
}

static uint32_t condition(struct obs *o)
{
	return condition_p(o, o->P);
}

static double model_var(const struct obs *o, const double *s, int j);

/* P = F P F' + Q over dt, F = I + A dt + (A dt)^2 / 2; the process noise
 * is taken at state s (the end of the step).  Shared by the filter's own
 * prediction and the forward prediction to a control tick (obs_pred). */
static void propagate_cov(const struct obs *o, const double *s, double P[N][N], double A[N][N],
			  double dt)
{
	double F[N][N], AT[N][N], FP[N][N];
	struct sparse_rows sa, sf;
	for (int i = 0; i < N; i++)
		for (int j = 0; j < N; j++)
			AT[i][j] = A[i][j] * dt;
	sparse_of(&sa, AT);
	sparse_mul(F, &sa, AT);
	for (int i = 0; i < N; i++)
		for (int j = 0; j < N; j++)
			F[i][j] = 0.5 * F[i][j] + AT[i][j] + (i == j ? 1.0 : 0.0);
	sparse_of(&sf, F);
	sparse_mul(FP, &sf, P);
	for (int i = 0; i < N; i++)
		for (int j = i; j < N; j++) {
			double acc = 0.0;
			for (unsigned q = 0; q < sf.n[j]; q++)
				acc += FP[i][sf.k[j][q]] * sf.a[j][q];
			P[i][j] = P[j][i] = acc;
		}
	const struct obs_cfg *g = &o->cfg;
	if (spring_mode(o)) {
		P[OBS_TH1][OBS_TH1] += g->q_c * g->q_c * dt;
		/* A measured element's force error (model_var) widens its
		 * measurement; an unmeasured one has no measurement, and the
		 * error went into pk1.  It goes into its velocity instead, as a
		 * force error correlated over tau_f. */
		P[MODEL_V1][MODEL_V1] += model_var(o, s, 0) * dt * g->tau_f;
	}
	for (int j = 0; j < 2; j++) {
		P[2 * j + 1][2 * j + 1] += g->q_v * g->q_v * dt;
		P[MODEL_PK1 + j][MODEL_PK1 + j] += g->q_p * g->q_p * dt;
		/* An exhaust scale wanders only where its element is measured
		 * (unmeasured, it would soak up the link's error) and air flows
		 * (a shut chamber says nothing about its exhaust; the scale ran
		 * to its bound there, obs-score's pulsating rig). */
		if ((g->chan_mask & (1u << j)) && o->u[j] > OBS_SHUT * MODEL_PA) {
			/* Faster while the exhaust is open and the element moves:
			 * the gap flow then changes over the cycle and tells the
			 * scale.  Still (an air cushion) or seated, the scale is
			 * not observable, it would wander along x, pk, th. */
			double x = s[2 * j], v = s[2 * j + 1];
			double w = x > 0.0 ? v * v / (v * v + g->v0_th * g->v0_th + 1e-12) : 0.0;
			P[OBS_TH1 + j][OBS_TH1 + j] +=
			    (g->q_th * g->q_th + w * g->q_thm * g->q_thm) * dt;
		}
	}
}

/* Predict over one sample period: RK4 for the state (d held), and the
 * covariance with the Jacobian at the start of the period. */
static int predict(struct obs *o, double A[N][N], double f[MODEL_NX])
{
	int rc = 0;
	/* The pressure rows of the last correction's Jacobian were taken at
	 * the predicted state of the previous instant, a correction away from
	 * where this period starts: reused for F, they save five model
	 * evaluations.  The mechanical rows are redone here, at no cost,
	 * because the seat contact switches within a sample. */
	if (o->a_valid) {
		memcpy(A, o->A, sizeof(o->A));
		mech_rows(o, &o->pm, o->s, A); /* the seat branch of this state */
	} else if ((rc = jacobian(o, o->s, A, f)) < 0)
		return rc;
	/* Kept for the forward prediction to a tick (obs_pred_advance). */
	memcpy(o->Ap, A, sizeof(o->Ap));
	set_scales(o, o->s);
	o->a_valid = 0;
	for (unsigned k = 0; k < o->nsub; k++) {
		if ((rc = integ_rk4_step(rhs, o, o->t, o->s, MODEL_NX, o->h)) < 0)
			return rc;
		o->t += o->h;
	}
	clamp_state(o, o->s);
	propagate_cov(o, o->s, o->P, A, o->T);
	return 0;
}

/* One scalar measurement z = H s (+ offset) with variance r, Joseph form:
 * P = (I - K H) P (I - K H)' + K r K'.  Returns 1 if gated out. */
static int correct(struct obs *o, const double *H, double nu, double r)
{
	double PH[N], K[N], hp[N];
	double S = r;
	for (int i = 0; i < N; i++) {
		double acc = 0.0;
		for (int k = 0; k < N; k++)
			acc += o->P[i][k] * H[k];
		PH[i] = acc;
	}
	for (int i = 0; i < N; i++)
		S += H[i] * PH[i];
	double nis = nu * nu / S;
	o->nis += o->nis_alpha * (fmin(nis, 1e6) - o->nis);
	if (!(nis <= o->cfg.gate))
		return 1;
	for (int i = 0; i < N; i++)
		K[i] = PH[i] / S;
	for (int i = 0; i < N; i++)
		o->s[i] += K[i] * nu;
	/* X = (I - K H) P, then X (I - K H)' = X - (X H') K'. */
	for (int j = 0; j < N; j++) {
		double acc = 0.0;
		for (int k = 0; k < N; k++)
			acc += H[k] * o->P[k][j];
		hp[j] = acc;
	}
	for (int i = 0; i < N; i++)
		for (int j = 0; j < N; j++)
			o->P[i][j] -= K[i] * hp[j];
	for (int i = 0; i < N; i++) {
		double acc = 0.0;
		for (int k = 0; k < N; k++)
			acc += o->P[i][k] * H[k];
		PH[i] = acc;
	}
	for (int i = 0; i < N; i++)
		for (int j = 0; j < N; j++)
			o->P[i][j] += -PH[i] * K[j] + K[i] * r * K[j];
	return 0;
}

/* Variance of the model's own acceleration error for element j: the seat,
 * spring, damper and link forces are known to cfg.rel_err (the +-15 % of a
 * rig that was calibrated, not measured), so where they are large (a seat
 * impact: kc x is tens of times the pressure force) the accelerometer says
 * little about the pressure and is weighted down. */
static double model_var(const struct obs *o, const double *s, int j)
{
	const struct model_params *p = &o->cfg.model;
	const struct model_chamber *c = &p->ch[j];
	double x = s[2 * j], v = s[2 * j + 1];
	double fs = x < 0.0 ? fmax(0.0, -p->kc * x - p->cc * v) : 0.0;
	double fl = p->c3 * (s[MODEL_X1] - s[MODEL_X2]) + p->k3 * (s[MODEL_V1] - s[MODEL_V2]);
	double e2 =
	    fs * fs + c->c * c->c * (x + c->lt) * (x + c->lt) + c->k * c->k * v * v + fl * fl;
	double r = o->cfg.rel_err / c->m;
	return r * r * e2;
}

static int healthy_state(const struct obs *o)
{
	for (int i = 0; i < N; i++)
		if (!isfinite(o->s[i]))
			return 0;
	return 1;
}

static void fault(struct obs *o, uint32_t bits)
{
	o->faults |= bits;
	o->reinits++;
	obs_reset(o, NULL);
}

int obs_update(struct obs *o, const double acc[OBS_NCH], unsigned valid)
{
	double A[N][N], f[MODEL_NX];
	if (!o)
		return -EINVAL;
	o->samples++;
	if (predict(o, A, f) < 0 || !healthy_state(o)) {
		fault(o, OBS_FAULT_NAN);
		return 1;
	}
	/* Blow-up is judged on the predicted covariance: a correction would
	 * hide it by pulling the variance down to the measurement's. */
	for (int i = 0; i < N; i++) {
		double d = o->P[i][i], b = o->cfg.blow_sd[i];
		if (!isfinite(d) || d > b * b) {
			fault(o, isfinite(d) ? OBS_FAULT_COV : OBS_FAULT_NAN);
			return 1;
		}
	}
	valid &= o->cfg.chan_mask;
	if (o->cfg.open_loop)
		valid = 0;

	if (valid) {
		/* H and the predicted acceleration at the predicted state. */
		if (jacobian(o, o->s, A, f) < 0) {
			fault(o, OBS_FAULT_NAN);
			return 1;
		}
		memcpy(o->A, A, sizeof(o->A));
		o->a_valid = 1;
		unsigned ngated = 0, nused = 0;
		double r = o->cfg.sigma_acc * o->cfg.sigma_acc, s0[N];
		memcpy(s0, o->s, sizeof(s0));
		for (int j = 0; j < OBS_NCH; j++) {
			if (!(valid & (1u << j)))
				continue;
			if (!isfinite(acc[j])) {
				o->faults |= OBS_FAULT_INPUT;
				continue;
			}
			nused++;
			/* Sequential scalar updates: the second channel's prediction
			 * moves with the first one's correction, linearised with the
			 * same H (one Jacobian per sample bounds the cost). */
			const double *H = A[2 * j + 1];
			double zp = f[2 * j + 1];
			for (int k = 0; k < N; k++)
				zp += H[k] * (o->s[k] - s0[k]);
			if (correct(o, H, acc[j] - zp, r + model_var(o, o->s, j))) {
				ngated++;
				o->gated++;
			}
		}
		o->gated_run = (nused && ngated == nused) ? o->gated_run + 1 : 0;
		clamp_state(o, o->s);
	}
	uint32_t bad = condition(o);
	if (!healthy_state(o))
		bad |= OBS_FAULT_NAN;
	if (o->nis > o->cfg.chi2_max)
		bad |= OBS_FAULT_CHI2;
	if (o->cfg.gated_max && o->gated_run > o->cfg.gated_max)
		bad |= OBS_FAULT_GATED;
	if (bad) {
		fault(o, bad);
		return 1;
	}
	memcpy(o->good, o->s, sizeof(o->good));
	return 0;
}

int obs_push(struct obs *o, unsigned chan, double accel)
{
	int rc = 0;
	if (!o || chan >= OBS_NCH)
		return -EINVAL;
	/* A channel the filter does not use must not count as an instant:
	 * it would add a prediction step and shift the time base. */
	if (!(o->cfg.chan_mask & (1u << chan)))
		return 0;
	/* A repeated channel, or the first channel of the mask (the ADC
	 * samples its channels in order), begins a new instant: what is
	 * pending was an instant whose other channels were lost. */
	unsigned first = o->cfg.chan_mask & (~o->cfg.chan_mask + 1u);
	if (o->pend_mask && ((o->pend_mask & (1u << chan)) || (1u << chan) == first)) {
		rc = obs_update(o, o->pend, o->pend_mask);
		o->pend_mask = 0;
	}
	o->pend[chan] = accel;
	o->pend_mask |= 1u << chan;
	if (o->pend_mask == o->cfg.chan_mask) {
		int r2 = obs_update(o, o->pend, o->pend_mask);
		o->pend_mask = 0;
		rc = rc ? rc : r2;
	}
	return rc;
}

/* Channels in a mask of at most two. */
static unsigned nbits(unsigned m)
{
	return (m & 1u) + ((m >> 1) & 1u);
}

int obs_flush(struct obs *o)
{
	if (!o)
		return -EINVAL;
	if (!o->pend_mask)
		return 0;
	unsigned missing = o->cfg.chan_mask & ~o->pend_mask;
	obs_update(o, o->pend, o->pend_mask);
	o->pend_mask = 0;
	return (int)nbits(missing);
}

long obs_gap(struct obs *o, unsigned long n)
{
	if (!o)
		return -EINVAL;
	unsigned long nch = nbits(o->cfg.chan_mask), have = nbits(o->pend_mask);
	if (nch == 0)
		return 0;
	if (have) {
		if (n < nch - have)
			return 0;
		n -= nch - have;
		obs_flush(o);
	}
	return (long)(n / nch);
}

/* An estimate from state s and covariance P at filter time t. */
static void fill_estimate(const struct obs *o, const double *s, const double P[N][N], double t,
			  struct obs_estimate *e)
{
	double acc[2];
	memset(e, 0, sizeof(*e));
	memcpy(e->x, s, sizeof(e->x));
	for (int j = 0; j < 2; j++) {
		e->pk_gauge[j] = s[MODEL_PK1 + j] - MODEL_PA;
		double v = P[MODEL_PK1 + j][MODEL_PK1 + j];
		e->pk_sd[j] = isfinite(v) && v > 0.0 ? sqrt(v) : 0.0;
		e->th[j] = s[OBS_TH1 + j];
	}
	struct model_params pm = o->pm;
	scaled_params(o, s, &pm);
	if (spring_mode(o))
		e->th[0] = 1.0; /* s[OBS_TH1] is g1, chamber 1's exhaust is unscaled */
	if (model_accel(&pm, s, acc) == 0) {
		e->acc[0] = acc[0];
		e->acc[1] = acc[1];
	}
	e->nis = isfinite(o->nis) ? o->nis : 0.0;
	e->t = t;
	e->faults = o->faults;
	e->reinits = o->reinits;
	e->samples = o->samples;
	e->gated = o->gated;
}

int obs_get(const struct obs *o, struct obs_estimate *e)
{
	if (!o || !e)
		return -EINVAL;
	fill_estimate(o, healthy_state(o) ? o->s : o->good, o->P, o->t, e);
	return 0;
}

/* ---- forward prediction to a control tick ------------------------------- */

void obs_pred_start(const struct obs *o, struct obs_pred *p)
{
	memcpy(p->s, healthy_state(o) ? o->s : o->good, sizeof(p->s));
	if (!healthy_state(o))
		p->s[OBS_TH1] = p->s[OBS_TH2] = 1.0;
	memcpy(p->P, o->P, sizeof(p->P));
	p->dt = 0.0;
	p->samples = o->samples;
	p->reinits = o->reinits;
}

/* obs_pred_advance, with the covariance step or without it. */
static int pred_advance(const struct obs *o, struct obs_pred *p, double dt, int cov)
{
	double A[N][N];
	struct model_params pm = o->pm;
	struct integ_model_ctx mc = { .p = &pm, .u = { o->u[0], o->u[1] } };
	if (!(dt >= 0.0) || !isfinite(dt))
		return -EINVAL;
	scaled_params(o, p->s, &pm);
	/* In pieces of at most one sample period, each with the filter's own
	 * sub-step and a covariance step from the last Jacobian (its pressure
	 * rows; the mechanical rows at the piece's state, as predict does). */
	while (dt > 1e-9) {
		double step = fmin(dt, o->T);
		unsigned nsub = (unsigned)ceil(step / o->h - 1e-9);
		double hh = step / (nsub ? nsub : 1u), t = o->t + p->dt;
		if (cov) {
			memcpy(A, o->Ap, sizeof(A));
			mech_rows(o, &pm, p->s, A);
		}
		for (unsigned k = 0; k < (nsub ? nsub : 1u); k++, t += hh)
			if (integ_rk4_step(integ_model_rhs, &mc, t, p->s, MODEL_NX, hh) < 0)
				return -EDOM;
		clamp_state(o, p->s);
		if (cov) {
			propagate_cov(o, p->s, p->P, A, step);
			if (condition_p(o, p->P) & OBS_FAULT_NAN)
				return -EDOM;
		} else {
			for (int i = 0; i < N; i++)
				if (!isfinite(p->s[i]))
					return -EDOM;
		}
		dt -= step;
		p->dt += step;
	}
	return 0;
}

int obs_pred_advance(const struct obs *o, struct obs_pred *p, double dt)
{
	return pred_advance(o, p, dt, 1);
}

int obs_pred_advance_state(const struct obs *o, struct obs_pred *p, double dt)
{
	return pred_advance(o, p, dt, 0);
}

int obs_pred_get(const struct obs *o, const struct obs_pred *p, struct obs_estimate *e)
{
	if (!o || !p || !e)
		return -EINVAL;
	for (int i = 0; i < N; i++)
		if (!isfinite(p->s[i]))
			return obs_get(o, e);
	fill_estimate(o, p->s, p->P, o->t + p->dt, e);
	return 0;
}

void obs_clear_faults(struct obs *o)
{
	if (o)
		o->faults = 0;
}
