/* model.h — the dual-chamber pneumatic self-exciting vibroactuator (paper Eq. 1–9).
 *
 * State x = (x1, v1, x2, v2, pk1, pk2): element lift off its seat [m] (positive
 * opens the exhaust gap and enlarges the chamber), velocity [m/s], absolute
 * chamber pressure [Pa].  Inputs u = (p1, p2): absolute supply pressures [Pa].
 * Pure C11: no I/O, no globals except const tables, no allocation.
 * Every choice and sign convention is written down in docs/model.md.
 */
#ifndef VIBRO_MODEL_H
#define VIBRO_MODEL_H

#include <stddef.h>

#define MODEL_NX 6     /* state dimension */
#define MODEL_NU 2     /* input dimension */
#define MODEL_PA 1.0e5 /* atmospheric pressure of the paper [Pa] */

enum model_state_index {
	MODEL_X1 = 0,
	MODEL_V1 = 1,
	MODEL_X2 = 2,
	MODEL_V2 = 3,
	MODEL_PK1 = 4,
	MODEL_PK2 = 5,
};

/* One chamber with its actuating element. */
struct model_chamber {
	double m;  /* vibrating mass [kg] */
	double rk; /* radius of the pressure-loaded face, force = pi rk^2 (pk - pa) [m] */
	double ra; /* radius of the volume-displacing face, dV = pi ra^2 dx [m] */
	double r;  /* supply throttle radius [m] */
	double lk; /* chamber length at the seat, V0 = pi rk^2 lk [m] */
	double lt; /* initial tightening: spring preload C lt onto the seat [m] */
	double c;  /* spring rate [N/m] */
	double k;  /* viscous damping [N s/m] */
	double rs; /* seat radius: annular exhaust gap area 2 pi rs x [m] */
	double rx; /* exhaust port radius: the gap area saturates at pi rx^2 [m] */
	double vd; /* dead volume (supply channel, port) added to the chamber [m^3] */
};

/* Model variants: candidate readings of what Eq. (5)-(9) leave open (the
 * exhaust law Psi_2, the supply law Psi_1 and the volume), one code path
 * each in model.c, all on the one parameter table (docs/model.md 7.5). */
enum model_variant {
	MODEL_V_SEAT = 0,     /* today's: gap 2 pi rs x, saturating at pi rx^2; V = Sk lk + Sa x */
	MODEL_V_LAP = 1,      /* the exhaust opens only after an overlap: gap 2 pi rs (x - lap) */
	MODEL_V_COVER = 2,    /* the lifting element covers the supply port over lcov */
	MODEL_V_EQ9 = 3,      /* Eq. (9) literally: V = Sk lk + Sa (x - lt), Sa the annulus */
	MODEL_V_SERIES = 4,   /* seat gap in series with the exhaust port (quasi-steady) */
	MODEL_V_EQ9LAP = 5,   /* eq9's volume and lap's exhaust overlap together */
	MODEL_V_EQ9COVER = 6, /* eq9's volume and cover's covered supply port together */
	MODEL_NVARIANT = 7,
};

struct model_params {
	struct model_chamber ch[2];
	double variant; /* enum model_variant, a number so that the one table holds it */
	double lap;	/* exhaust overlap of MODEL_V_LAP and _EQ9LAP, both chambers [m] */
	double lcov;	/* lift that covers the supply port, MODEL_V_COVER and _EQ9COVER [m] */
	double c3;	/* synchronising link spring rate [N/m] (0 = independent) */
	double k3;	/* synchronising link damping [N s/m] */
	double mu;	/* discharge coefficient of the supply throttles [-] */
	double mue;	/* discharge coefficient of the exhaust gaps [-] */
	double beta;	/* polytropic exponent of the chamber gas, Eq. (9) [-] */
	double kap;	/* isentropic exponent of air in the orifice law [-] */
	double rgas;	/* specific gas constant of air [J/(kg K)] */
	double ts;	/* supply temperature [K] */
	double kc;	/* seat contact stiffness [N/m] */
	double cc;	/* seat contact damping [N s/m] */
	double sigl;	/* pressure ratio above which the orifice law is linear [-] */
	/* Derived constants of the orifice law, filled by model_params_default()
	 * and model_param_set(); the model recomputes them itself when kap or
	 * sigl were written directly, so they can never be stale. */
	struct model_orifice_k {
		double kap, sigl;     /* the values they were derived from */
		double crit;	      /* critical pressure ratio */
		double psic;	      /* flow function when choked */
		double psil;	      /* flow function at sigl */
		double inv_kap, coef; /* 1/kap, 2 kap/(kap-1) */
	} ok;
};

/* Refresh p->ok after kap or sigl changed. */
void model_params_derive(struct model_params *p);

/* The variant of p (MODEL_V_SEAT if p->variant is not a valid index). */
enum model_variant model_variant_of(const struct model_params *p);
/* Name of variant v ("seat", "lap", ...), NULL beyond MODEL_NVARIANT. */
const char *model_variant_name(int v);
/* Index of the variant called name (or written as its number), -ENOENT if none. */
int model_variant_find(const char *name);

/* Default parameter set: the calibrated row-1 rig of Table 1 (docs/model.md). */
struct model_params model_params_default(void);

/* Right-hand side dx/dt = f(t, x, u).  Returns 0, or -EINVAL on a non-finite
 * state or a non-positive pressure/volume (the caller stops integrating). */
int model_deriv(const struct model_params *p, double t, const double x[MODEL_NX],
		const double u[MODEL_NU], double dx[MODEL_NX]);

/* The elements' accelerations dv1/dt, dv2/dt alone, bit for bit
 * model_deriv's dx[MODEL_V1], dx[MODEL_V2] (one code computes both), with
 * no gas law: what an accelerometer reads, for about an eighth of the cost
 * (134 against 1035 instructions a call under callgrind, session 10).
 * Returns 0, or -EINVAL on a non-finite state, a non-positive pressure or a
 * non-finite result. */
int model_accel(const struct model_params *p, const double x[MODEL_NX], double acc[2]);

/* Rest state: both elements on their seats, chambers at atmospheric pressure. */
void model_rest_state(double x[MODEL_NX]);

/* Mass flow [kg/s] from upstream (pu, density rhou) to downstream pd through an
 * orifice of effective area mu*A (De Saint-Venant–Wantzel, with a laminar branch
 * for sigma > sigl).  Negative when pd > pu (flow reverses, upstream density is
 * then rhod). */
double model_orifice_flow(const struct model_params *p, double mua, double pu, double rhou,
			  double pd, double rhod);

/* Mechanical energy (kinetic + springs + link + seat contact) [J]: the gas
 * exchanges work with it, so it is not conserved; the tests use it to show
 * that a seat impact never adds energy. */
double model_mech_energy(const struct model_params *p, const double x[MODEL_NX]);

/* ---- parameter table: the single definition of every key ---------------- */
struct model_param_desc {
	const char *key;  /* --set key, config key, docs row */
	const char *unit; /* SI unit */
	double def;	  /* default value */
	double min, max;  /* accepted range (inclusive) */
	const char *doc;  /* one line */
	size_t offset;	  /* offsetof(struct model_params, ...) */
};

/* Table access: index 0 .. model_param_count()-1, NULL beyond. */
size_t model_param_count(void);
const struct model_param_desc *model_param_at(size_t i);
const struct model_param_desc *model_param_find(const char *key);

/* Set key to value: 0, -ENOENT unknown key, -ERANGE out of [min, max] or not finite. */
int model_param_set(struct model_params *p, const char *key, double value);
/* Read key: 0 or -ENOENT. */
int model_param_get(const struct model_params *p, const char *key, double *value);

/* ---- Table 1 rows 1-4 of the paper: the calibration cases --------------- */
struct model_case_entry {
	double m, rk, lk, p, lt; /* rig: kg, m, m, supply ratio P/Pa, m */
	double a, f;		 /* no link: amplitude [m] (0 = fading), frequency [Hz] */
	double a_link, f_link;	 /* with link (C3 = 5900 N/m, K3 = 30 N s/m) */
};
struct model_case {
	int row;
	struct model_case_entry ch[2];
};
#define MODEL_NCASES  4
#define MODEL_LINK_C3 5900.0
#define MODEL_LINK_K3 30.0
extern const struct model_case model_cases[MODEL_NCASES];

/* Apply case c to p (masses, radii, lengths, tightening, link on or off) and
 * set the absolute supply pressures u [Pa]. */
void model_case_apply(const struct model_case *c, int link, struct model_params *p,
		      double u[MODEL_NU]);

#endif
