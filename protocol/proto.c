/* proto.c — the table-driven codec: bit packing, range checks, lookup. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>
#include <strings.h>

#include "protocol/proto.h"

static const size_t kind_size[PROTO_K_COUNT] = {
	[PROTO_K_NMT] = sizeof(struct proto_nmt),
	[PROTO_K_SYNC] = 0,
	[PROTO_K_HEARTBEAT] = sizeof(struct proto_heartbeat),
	[PROTO_K_EMCY] = sizeof(struct proto_emcy),
	[PROTO_K_REG_SETPOINT] = sizeof(struct proto_reg_setpoint),
	[PROTO_K_REG_ACTUAL] = sizeof(struct proto_reg_actual),
	[PROTO_K_ADC] = sizeof(struct proto_adc),
	[PROTO_K_MODE_CMD] = sizeof(struct proto_mode_cmd),
	[PROTO_K_TARGET_CMD] = sizeof(struct proto_target_cmd),
	[PROTO_K_STATUS_MODE] = sizeof(struct proto_status_mode),
	[PROTO_K_STATUS_PRESSURE] = sizeof(struct proto_status_pressure),
	[PROTO_K_STATUS_MOTION] = sizeof(struct proto_status_motion),
	[PROTO_K_STATUS_TRACK] = sizeof(struct proto_status_track),
	[PROTO_K_STATUS_CLOCK] = sizeof(struct proto_status_clock),
};

const char *proto_strerror(int err)
{
	switch (err) {
	case PROTO_OK:
		return "ok";
	case PROTO_CLAMPED:
		return "ok, value clamped to its limits";
	case PROTO_SKIP:
		return "nothing to decode (blank or comment line)";
	case PROTO_E_ID:
		return "unknown CAN identifier";
	case PROTO_E_NODE:
		return "frame for a node that is not configured";
	case PROTO_E_LEN:
		return "payload length differs from the frame definition";
	case PROTO_E_RANGE:
		return "signal value out of range";
	case PROTO_E_RESERVED:
		return "reserved bit set";
	case PROTO_E_FORMAT:
		return "wrong frame format (RTR, extended ID, error frame, or CAN FD/classic)";
	case PROTO_E_ARG:
		return "invalid argument";
	case PROTO_E_CONFIG:
		return "invalid protocol configuration";
	case PROTO_E_SYNTAX:
		return "candump line syntax error";
	default:
		return "unknown protocol error";
	}
}

static const char *const node_names[PROTO_NODE_COUNT + 1] = {
	[PROTO_NODE_DAEMON] = "VIBROD", [PROTO_NODE_REG1] = "REG1", [PROTO_NODE_REG2] = "REG2",
	[PROTO_NODE_ADC] = "ADC",	[PROTO_NODE_NONE] = "HOST",
};

const char *proto_node_name(enum proto_node n)
{
	if ((unsigned)n > PROTO_NODE_NONE)
		return "?";
	return node_names[n];
}

static const char *const fault_names[PROTO_FAULT_NBITS] = {
	"hb_reg1",	   "hb_reg2",	    "hb_adc",	     "track_reg1", "track_reg2", "bus_off",
	"observer",	   "overpressure1", "overpressure2", "emcy_reg1",  "emcy_reg2",	 "emcy_adc",
	"confirm_timeout", "can_error",	    "adc_seq",	     "internal",   "stall",
};

const char *proto_fault_name(unsigned bit)
{
	return bit < PROTO_FAULT_NBITS ? fault_names[bit] : NULL;
}

const char *proto_emcy_name(uint16_t code)
{
	switch (code) {
	case PROTO_EMCY_NONE:
		return "error_reset";
	case PROTO_EMCY_GENERIC:
		return "generic";
	case PROTO_EMCY_HARDWARE:
		return "hardware";
	case PROTO_EMCY_SOFTWARE:
		return "software";
	case PROTO_EMCY_CAN_OVERRUN:
		return "can_overrun";
	case PROTO_EMCY_CAN_PASSIVE:
		return "can_error_passive";
	case PROTO_EMCY_HEARTBEAT:
		return "heartbeat_timeout";
	case PROTO_EMCY_BUS_OFF_RECOVERED:
		return "bus_off_recovered";
	case PROTO_EMCY_PDO_LENGTH:
		return "pdo_length";
	case PROTO_EMCY_OVERPRESSURE:
		return "overpressure";
	case PROTO_EMCY_SETPOINT_DEV:
		return "setpoint_deviation";
	case PROTO_EMCY_DAEMON_FAULT:
		return "daemon_fault";
	default:
		return NULL;
	}
}

const char *proto_value_name(const struct proto_signal *s, int64_t v)
{
	if (!s->vals)
		return NULL;
	for (const struct proto_value_name *p = s->vals; p->name; p++)
		if (p->value == v)
			return p->name;
	return NULL;
}

/* ---- configuration ---------------------------------------------------------- */

void proto_config_default(struct proto_config *cfg)
{
	memset(cfg, 0, sizeof(*cfg));
	cfg->node[PROTO_NODE_DAEMON] = 0x01;
	cfg->node[PROTO_NODE_REG1] = 0x10;
	cfg->node[PROTO_NODE_REG2] = 0x11;
	cfg->node[PROTO_NODE_ADC] = 0x20;
	cfg->pressure_scale = 100.0;
	cfg->accel_scale = 0.02;
	for (int k = 0; k < 2; k++) {
		cfg->sp_min[k] = 0.0;
		cfg->sp_max[k] = 800e3;
	}
}

uint32_t proto_cob_id(const struct proto_config *cfg, enum proto_frame f)
{
	if ((unsigned)f >= PROTO_F_COUNT)
		return 0xFFFFFFFFu;
	if (cfg->cob_id[f])
		return cfg->cob_id[f];
	const struct proto_frame_def *d = &proto_frames[f];
	return d->base + (d->node == PROTO_NODE_NONE ? 0u : cfg->node[d->node]);
}

double proto_signal_scale(const struct proto_config *cfg, const struct proto_signal *s)
{
	switch (s->sref) {
	case PROTO_SC_PRESSURE:
		return cfg->pressure_scale;
	case PROTO_SC_ACCEL:
		return cfg->accel_scale;
	default:
		return s->scale;
	}
}

__attribute__((format(printf, 3, 4))) static int config_fail(char *why, size_t n, const char *fmt,
							     ...)
{
	if (why && n) {
		va_list ap;
		va_start(ap, fmt);
		vsnprintf(why, n, fmt, ap);
		va_end(ap);
	}
	return PROTO_E_CONFIG;
}

static bool sp_fits(double v, double scale)
{
	double r = v / scale;
	return isfinite(r) && r >= -32768.0 && r <= 32767.0;
}

static int check_nodes(const struct proto_config *cfg, char *why, size_t n)
{
	for (unsigned i = 0; i < PROTO_NODE_COUNT; i++) {
		if (cfg->node[i] < 1 || cfg->node[i] > 127)
			return config_fail(why, n,
					   "node ID %u of %s is outside 1..127; set a free "
					   "CANopen node ID",
					   cfg->node[i], node_names[i]);
		for (unsigned j = 0; j < i; j++)
			if (cfg->node[i] == cfg->node[j])
				return config_fail(why, n,
						   "node ID %u is used by both %s and %s; give "
						   "each node its own ID",
						   cfg->node[i], node_names[j], node_names[i]);
	}
	return PROTO_OK;
}

static int check_ids(const struct proto_config *cfg, char *why, size_t n)
{
	for (unsigned f = 0; f < PROTO_F_COUNT; f++) {
		uint32_t id = proto_cob_id(cfg, (enum proto_frame)f);
		if (id > CAN_SFF_MASK)
			return config_fail(why, n,
					   "COB-ID 0x%X of %s does not fit 11 bits (max 0x7FF)", id,
					   proto_frames[f].name);
		for (unsigned g = 0; g < f; g++)
			if (proto_cob_id(cfg, (enum proto_frame)g) == id)
				return config_fail(
				    why, n,
				    "COB-ID 0x%03X is used by both %s and %s; change "
				    "a node ID or a COB-ID override",
				    id, proto_frames[g].name, proto_frames[f].name);
	}
	return PROTO_OK;
}

int proto_config_check(const struct proto_config *cfg, char *why, size_t why_len)
{
	if (!cfg)
		return PROTO_E_ARG;
	int rc = check_nodes(cfg, why, why_len);
	if (rc == PROTO_OK)
		rc = check_ids(cfg, why, why_len);
	if (rc < 0)
		return rc;
	if (!(cfg->pressure_scale > 0) || !isfinite(cfg->pressure_scale) ||
	    !(cfg->accel_scale > 0) || !isfinite(cfg->accel_scale))
		return config_fail(
		    why, why_len,
		    "pressure scale %g Pa/LSB and acceleration scale %g m/s2/LSB must "
		    "be positive",
		    cfg->pressure_scale, cfg->accel_scale);
	for (unsigned k = 0; k < 2; k++)
		if (!(cfg->sp_min[k] <= cfg->sp_max[k]) ||
		    !sp_fits(cfg->sp_min[k], cfg->pressure_scale) ||
		    !sp_fits(cfg->sp_max[k], cfg->pressure_scale))
			return config_fail(
			    why, why_len,
			    "set point limits of regulator %u (%g..%g Pa): need min <= "
			    "max, both within 32767 * pressure scale",
			    k + 1, cfg->sp_min[k], cfg->sp_max[k]);
	return PROTO_OK;
}

/* ---- bit and field access ----------------------------------------------------- */

/* Bit fields in Intel (little-endian) order, a byte's worth at a time:
 * every frame in or out passes here (over a thousand ADC frames a second),
 * and a loop per bit made the codec 10 % of vibrod's instructions. */
static uint64_t get_bits(const uint8_t *d, unsigned start, unsigned len)
{
	uint64_t v = 0;
	for (unsigned got = 0; got < len;) {
		unsigned b = start + got, off = b & 7u, take = 8u - off;
		if (take > len - got)
			take = len - got;
		v |= (uint64_t)((d[b >> 3] >> off) & ((1u << take) - 1u)) << got;
		got += take;
	}
	return v;
}

static void put_bits(uint8_t *d, unsigned start, unsigned len, uint64_t v)
{
	for (unsigned put = 0; put < len;) {
		unsigned b = start + put, off = b & 7u, take = 8u - off;
		if (take > len - put)
			take = len - put;
		d[b >> 3] |= (uint8_t)(((v >> put) & ((1u << take) - 1u)) << off);
		put += take;
	}
}

static size_t elem_size(enum proto_ftype t)
{
	switch (t) {
	case PROTO_FT_U8:
		return 1;
	case PROTO_FT_U16:
		return 2;
	case PROTO_FT_U32:
		return 4;
	case PROTO_FT_BOOL:
		return sizeof(bool);
	default:
		return sizeof(double);
	}
}

static void *field_ptr(const struct proto_signal *s, void *msg, unsigned idx)
{
	return (char *)msg + s->foff + idx * elem_size(s->ftype);
}

/* Valid raw range of a signal in a given frame, set point limits included. */
static void raw_limits(const struct proto_config *cfg, const struct proto_frame_def *fd,
		       const struct proto_signal *s, int64_t *lo, int64_t *hi)
{
	*lo = s->raw_min;
	*hi = s->raw_max;
	int reg = s->lim == PROTO_LIM_SP_FRAME ? fd->reg
		  : s->lim == PROTO_LIM_SP1    ? 0
		  : s->lim == PROTO_LIM_SP2    ? 1
					       : -1;
	if (reg < 0)
		return;
	double sc = proto_signal_scale(cfg, s);
	int64_t a = (int64_t)ceil(cfg->sp_min[reg] / sc - 1e-9);
	int64_t b = (int64_t)floor(cfg->sp_max[reg] / sc + 1e-9);
	if (a > *lo)
		*lo = a;
	if (b < *hi)
		*hi = b;
}

void proto_signal_limits(const struct proto_config *cfg, enum proto_frame f,
			 const struct proto_signal *s, int64_t *lo, int64_t *hi)
{
	raw_limits(cfg, &proto_frames[f], s, lo, hi);
}

static bool in_value_set(const struct proto_signal *s, int64_t v)
{
	return !s->vals || proto_value_name(s, v) != NULL;
}

/* Raw value of one element from the message struct; clamps where allowed. */
static int field_to_raw(const struct proto_config *cfg, const struct proto_frame_def *fd,
			const struct proto_signal *s, const void *msg, unsigned idx, int64_t *raw)
{
	int64_t lo, hi;
	raw_limits(cfg, fd, s, &lo, &hi);
	const void *p = field_ptr(s, (void *)(uintptr_t)msg, idx);
	int64_t r;
	switch (s->ftype) {
	case PROTO_FT_U8:
		r = *(const uint8_t *)p;
		break;
	case PROTO_FT_U16:
		r = *(const uint16_t *)p;
		break;
	case PROTO_FT_U32:
		r = *(const uint32_t *)p;
		break;
	case PROTO_FT_BOOL:
		r = *(const bool *)p ? 1 : 0;
		break;
	default: {
		double v = (*(const double *)p - s->offset) / proto_signal_scale(cfg, s);
		if (isnan(v))
			return PROTO_E_RANGE;
		/* A millionth of a step of slack: a raw limit times a decimal
		 * scale, divided again, lands a rounding error beyond it (0.65535
		 * / 1e-5 > 65535), which is the limit, not a clamped value. */
		if (s->lim != PROTO_LIM_NONE && (v < (double)lo - 1e-6 || v > (double)hi + 1e-6)) {
			*raw = v < (double)lo ? lo : hi;
			return PROTO_CLAMPED;
		}
		if (v < (double)lo - 0.5 || v > (double)hi + 0.5)
			return PROTO_E_RANGE;
		r = llround(v);
		if (r < lo || r > hi) /* rounding at the very edge */
			r = r < lo ? lo : hi;
		*raw = r;
		return PROTO_OK;
	}
	}
	if (r < lo || r > hi || (s->mask && (r & ~(int64_t)s->mask)) || !in_value_set(s, r))
		return PROTO_E_RANGE;
	*raw = r;
	return PROTO_OK;
}

void proto_field_store(const struct proto_signal *s, void *msg, unsigned idx, double v)
{
	void *p = field_ptr(s, msg, idx);
	switch (s->ftype) {
	case PROTO_FT_U8:
		*(uint8_t *)p = (uint8_t)v;
		break;
	case PROTO_FT_U16:
		*(uint16_t *)p = (uint16_t)v;
		break;
	case PROTO_FT_U32:
		*(uint32_t *)p = (uint32_t)v;
		break;
	case PROTO_FT_BOOL:
		*(bool *)p = v != 0;
		break;
	default:
		*(double *)p = v;
		break;
	}
}

static void raw_to_field(const struct proto_config *cfg, const struct proto_signal *s, void *msg,
			 unsigned idx, int64_t r)
{
	/* Integer fields hold the raw value (exact in a double up to 2^53);
	 * physical fields the scaled one. */
	double v = s->ftype == PROTO_FT_F64 ? (double)r * proto_signal_scale(cfg, s) + s->offset
					    : (double)r;
	proto_field_store(s, msg, idx, v);
}

static int64_t read_raw(const struct proto_signal *s, const uint8_t *data, unsigned idx)
{
	uint64_t u = get_bits(data, s->start + idx * s->stride, s->len);
	if (s->is_signed && s->len < 64 && (u >> (s->len - 1)) & 1u)
		return (int64_t)u - (int64_t)(1ULL << s->len);
	return (int64_t)u;
}

/* ---- encode --------------------------------------------------------------------- */

int proto_encode(const struct proto_config *cfg, enum proto_frame f, const void *msg,
		 struct canfd_frame *out)
{
	if (!cfg || !out || (unsigned)f >= PROTO_F_COUNT)
		return PROTO_E_ARG;
	const struct proto_frame_def *fd = &proto_frames[f];
	const struct proto_layout *l = fd->layout;
	if (l->n_sig && !msg)
		return PROTO_E_ARG;
	memset(out, 0, sizeof(*out));
	out->can_id = proto_cob_id(cfg, f);
	out->len = l->len;
	int rc = PROTO_OK;
	for (unsigned i = 0; i < l->n_sig; i++) {
		const struct proto_signal *s = &l->sig[i];
		for (unsigned k = 0; k < s->count; k++) {
			int64_t raw;
			int r = field_to_raw(cfg, fd, s, msg, k, &raw);
			if (r < 0)
				return r;
			if (r == PROTO_CLAMPED)
				rc = PROTO_CLAMPED;
			put_bits(out->data, s->start + k * s->stride, s->len,
				 (uint64_t)raw & (s->len >= 64 ? ~0ULL : (1ULL << s->len) - 1));
		}
	}
	return rc;
}

int proto_encode_can(const struct proto_config *cfg, enum proto_frame f, const void *msg,
		     struct can_frame *out)
{
	if (!out || (unsigned)f >= PROTO_F_COUNT || proto_frames[f].layout->fd)
		return PROTO_E_ARG;
	struct canfd_frame tmp;
	int rc = proto_encode(cfg, f, msg, &tmp);
	if (rc < 0)
		return rc;
	memset(out, 0, sizeof(*out));
	out->can_id = tmp.can_id;
	out->len = tmp.len;
	memcpy(out->data, tmp.data, sizeof(out->data));
	return rc;
}

/* ---- decode --------------------------------------------------------------------- */

static int fail(struct proto_event *ev, int err, int sig, int64_t raw)
{
	ev->bad_signal = sig;
	ev->bad_raw = raw;
	return err;
}

/* Reserved bits are those no signal covers; they must be zero so that
 * encode(decode(f)) reproduces f exactly. */
static int check_reserved(const struct proto_layout *l, const uint8_t *data, struct proto_event *ev)
{
	uint8_t cov[CANFD_MAX_DLEN] = { 0 };
	for (unsigned i = 0; i < l->n_sig; i++) {
		const struct proto_signal *s = &l->sig[i];
		for (unsigned k = 0; k < s->count; k++)
			put_bits(cov, s->start + k * s->stride, s->len, ~0ULL);
	}
	for (unsigned b = 0; b < l->len; b++)
		if (data[b] & (uint8_t)~cov[b])
			return fail(ev, PROTO_E_RESERVED, -1, b);
	return PROTO_OK;
}

static int decode_payload(const struct proto_config *cfg, enum proto_frame f,
			  const struct canfd_frame *fr, bool fd, void *msg, struct proto_event *ev)
{
	const struct proto_frame_def *def = &proto_frames[f];
	const struct proto_layout *l = def->layout;
	ev->frame = f;
	ev->kind = l->kind;
	ev->node = def->node == PROTO_NODE_NONE ? def->sender : def->node;
	if (fd != l->fd)
		return fail(ev, PROTO_E_FORMAT, -1, l->fd);
	if (fr->len != l->len)
		return fail(ev, PROTO_E_LEN, -1, l->len);
	int rc = check_reserved(l, fr->data, ev);
	if (rc < 0)
		return rc;
	if (msg && kind_size[l->kind])
		memset(msg, 0, kind_size[l->kind]);
	for (unsigned i = 0; i < l->n_sig; i++) {
		const struct proto_signal *s = &l->sig[i];
		int64_t lo, hi;
		raw_limits(cfg, def, s, &lo, &hi);
		for (unsigned k = 0; k < s->count; k++) {
			int64_t r = read_raw(s, fr->data, k);
			if (s->mask && (r & ~(int64_t)s->mask))
				return fail(ev, PROTO_E_RESERVED, (int)i, r);
			if (r < lo || r > hi || !in_value_set(s, r))
				return fail(ev, PROTO_E_RANGE, (int)i, r);
			if (msg)
				raw_to_field(cfg, s, msg, k, r);
		}
	}
	if (msg && l->kind == PROTO_K_ADC)
		((struct proto_adc *)msg)->n = l->sig[1].count;
	return PROTO_OK;
}

static bool is_our_node(const struct proto_config *cfg, unsigned node)
{
	for (unsigned i = 0; i < PROTO_NODE_COUNT; i++)
		if (cfg->node[i] == node)
			return true;
	return false;
}

enum proto_frame proto_frame_by_id(const struct proto_config *cfg, uint32_t can_id)
{
	for (unsigned f = 0; f < PROTO_F_COUNT; f++)
		if (proto_cob_id(cfg, (enum proto_frame)f) == can_id)
			return (enum proto_frame)f;
	return PROTO_F_NONE;
}

enum proto_frame proto_frame_by_name(const char *name)
{
	for (unsigned f = 0; f < PROTO_F_COUNT; f++)
		if (!strcasecmp(name, proto_frames[f].name))
			return (enum proto_frame)f;
	return PROTO_F_NONE;
}

static void event_init(struct proto_event *ev, uint32_t id)
{
	memset(ev, 0, sizeof(*ev));
	ev->frame = PROTO_F_NONE;
	ev->node = PROTO_NODE_NONE;
	ev->can_id = id;
	ev->bad_signal = -1;
}

static int check_format(const struct canfd_frame *f, struct proto_event *ev)
{
	if (f->can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG | CAN_ERR_FLAG))
		return fail(ev, PROTO_E_FORMAT, -1, 0);
	return PROTO_OK;
}

/* A CANopen function code (EMCY, PDOs, heartbeat) with a node we do not know. */
static bool foreign_node(const struct proto_config *cfg, uint32_t id)
{
	uint32_t fn = id & 0x780u, node = id & 0x7Fu;
	bool node_fn = fn == 0x080 || (fn >= 0x180 && fn <= 0x500) || fn == 0x700;
	return node_fn && node != 0 && !is_our_node(cfg, node);
}

int proto_decode(const struct proto_config *cfg, const struct canfd_frame *f, bool fd,
		 struct proto_event *ev)
{
	if (!cfg || !f || !ev)
		return PROTO_E_ARG;
	event_init(ev, f->can_id & CAN_EFF_MASK);
	ev->len = f->len;
	int rc = check_format(f, ev);
	if (rc < 0)
		return rc;
	enum proto_frame fr = proto_frame_by_id(cfg, f->can_id);
	if (fr == PROTO_F_NONE)
		return fail(ev, foreign_node(cfg, f->can_id) ? PROTO_E_NODE : PROTO_E_ID, -1, 0);
	rc = decode_payload(cfg, fr, f, fd, &ev->u, ev);
	if (rc == PROTO_OK && ev->kind == PROTO_K_NMT && ev->u.nmt.node &&
	    !is_our_node(cfg, ev->u.nmt.node))
		return fail(ev, PROTO_E_NODE, 1, ev->u.nmt.node);
	return rc;
}

int proto_decode_can(const struct proto_config *cfg, const struct can_frame *f,
		     struct proto_event *ev)
{
	if (!f)
		return PROTO_E_ARG;
	struct canfd_frame tmp;
	memset(&tmp, 0, sizeof(tmp));
	tmp.can_id = f->can_id;
	/* a classic frame cannot carry more than 8 bytes, whatever its DLC says */
	tmp.len = f->len;
	memcpy(tmp.data, f->data, sizeof(f->data));
	if (f->len > CAN_MAX_DLEN)
		tmp.len = (uint8_t)(CAN_MAX_DLEN + 1);
	return proto_decode(cfg, &tmp, false, ev);
}

int proto_decode_as(const struct proto_config *cfg, enum proto_frame want,
		    const struct canfd_frame *f, bool fd, void *msg, struct proto_event *ev)
{
	struct proto_event local;
	if (!ev)
		ev = &local;
	if (!cfg || !f || (unsigned)want >= PROTO_F_COUNT)
		return PROTO_E_ARG;
	event_init(ev, f->can_id & CAN_EFF_MASK);
	ev->len = f->len;
	int rc = check_format(f, ev);
	if (rc < 0)
		return rc;
	uint32_t id = proto_cob_id(cfg, want);
	if (f->can_id != id) {
		bool same_fn = proto_frames[want].node != PROTO_NODE_NONE &&
			       (f->can_id & 0x780u) == (id & 0x780u);
		return fail(ev, same_fn ? PROTO_E_NODE : PROTO_E_ID, -1, 0);
	}
	return decode_payload(cfg, want, f, fd, msg, ev);
}

/* ---- sample frames (for docs, the canmatrix cross-check and the plant) ----- */

static uint64_t sample_rng(uint64_t *s)
{
	*s ^= *s << 13;
	*s ^= *s >> 7;
	*s ^= *s << 17;
	return *s;
}

static int64_t sample_value(const struct proto_config *cfg, const struct proto_frame_def *fd,
			    const struct proto_signal *s, unsigned variant, uint64_t *seed)
{
	int64_t lo, hi;
	raw_limits(cfg, fd, s, &lo, &hi);
	if (s->vals) {
		int64_t pick[32];
		unsigned n = 0;
		for (const struct proto_value_name *v = s->vals; v->name && n < 32; v++)
			if (v->value >= lo && v->value <= hi)
				pick[n++] = v->value;
		unsigned i = variant == 0   ? 0
			     : variant == 1 ? n - 1
					    : (unsigned)(sample_rng(seed) % n);
		return pick[i];
	}
	if (s->mask)
		return variant == 0   ? 0
		       : variant == 1 ? s->mask
				      : (int64_t)(sample_rng(seed) & s->mask);
	if (variant < 2)
		return variant ? hi : lo;
	return lo + (int64_t)(sample_rng(seed) % (uint64_t)(hi - lo + 1));
}

int proto_sample_frame(const struct proto_config *cfg, enum proto_frame f, unsigned variant,
		       struct canfd_frame *out)
{
	if (!cfg || !out || (unsigned)f >= PROTO_F_COUNT)
		return PROTO_E_ARG;
	const struct proto_frame_def *fd = &proto_frames[f];
	const struct proto_layout *l = fd->layout;
	uint64_t seed =
	    0x2545F4914F6CDD1Dull ^ ((uint64_t)variant * 0x9E3779B97F4A7C15ull) ^ (uint64_t)f;
	memset(out, 0, sizeof(*out));
	out->can_id = proto_cob_id(cfg, f);
	out->len = l->len;
	for (unsigned i = 0; i < l->n_sig; i++) {
		const struct proto_signal *s = &l->sig[i];
		for (unsigned k = 0; k < s->count; k++) {
			uint64_t raw = (uint64_t)sample_value(cfg, fd, s, variant, &seed);
			put_bits(out->data, s->start + k * s->stride, s->len,
				 raw & ((1ULL << s->len) - 1));
		}
	}
	/* NMT to a random node we do not know would not decode: address all */
	if (l->kind == PROTO_K_NMT && variant >= 1)
		out->data[1] = variant == 1 ? cfg->node[PROTO_NODE_REG2] : 0;
	return PROTO_OK;
}
