/* Native hFF (and first-achiever exploration) for sct_search.heuristics.RelaxedExploration.
 *
 * A line-by-line port of the pure-Python algorithms in heuristics.py and landmarks.py over
 * the same relaxed-operator arrays: the same bucket queue (last in, first out within a
 * bucket), the same supporters and the same relaxed-plan extraction, so heuristic values,
 * helpful actions and relaxed plans are identical to the Python fallback.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define UNREACHED ((int64_t)1 << 62)
#define PRE_WEIGHT ((int64_t)1 << 40)
/* an operator's pending value reaches this with its last precondition (hadd sums stay below) */
#define FIRES (-(PRE_WEIGHT >> 1))

typedef struct {
    int *data;
    Py_ssize_t len, cap;
} Stack;

typedef struct {
    PyObject_HEAD
    Py_ssize_t n_atoms, n_facts, n_ops, n_bytes;
    Py_ssize_t n_negated, n_goals, n_free, n_groups;
    int *negated_atom, *negated_fact; /* per negated atom: its bit and its "not" fact */
    Py_ssize_t *pre_start, *add_start, *member_start; /* CSR offsets, n_ops + 1 each */
    int *pre, *add, *members;
    Py_ssize_t *single_start, *multi_start, *required_start; /* per fact, n_facts + 1 */
    int *single, *multi, *required;
    int *free_ops, *goals;
    char *is_goal;
    char *step; /* per operator: hadd's step, 0 (axioms) or 1 */
    int *group; /* per operator: the real operator hFF counts it as (-1: none); NULL: itself */
    int64_t *pending_init;
    /* per-call work arrays */
    int64_t *dist, *pending;
    int *supporter, *facts, *stack, *preferred, *unsat, *fire, *queue;
    int64_t *plan; /* per relaxed-plan operator: the distance of its fact << 32 | extraction order */
    int *plan_ops, *plan_sorted; /* relaxed-plan operators in extraction order / level order */
    char *reached;
    unsigned int *op_mark, *fact_mark, *group_mark;
    unsigned int stamp;
    Stack *buckets;
    Py_ssize_t n_buckets; /* allocated bucket stacks */
} Exploration;

static void free_all(Exploration *self) {
    void **ptrs[] = {(void **)&self->negated_atom, (void **)&self->negated_fact,
                     (void **)&self->pre_start, (void **)&self->add_start, (void **)&self->member_start,
                     (void **)&self->pre, (void **)&self->add, (void **)&self->members,
                     (void **)&self->single_start, (void **)&self->multi_start,
                     (void **)&self->required_start, (void **)&self->single, (void **)&self->multi,
                     (void **)&self->required, (void **)&self->free_ops, (void **)&self->goals,
                     (void **)&self->is_goal, (void **)&self->pending_init, (void **)&self->dist,
                     (void **)&self->pending, (void **)&self->supporter, (void **)&self->facts,
                     (void **)&self->stack, (void **)&self->preferred, (void **)&self->unsat,
                     (void **)&self->fire, (void **)&self->queue, (void **)&self->reached,
                     (void **)&self->plan, (void **)&self->plan_ops, (void **)&self->plan_sorted,
                     (void **)&self->op_mark, (void **)&self->fact_mark, (void **)&self->step,
                     (void **)&self->group, (void **)&self->group_mark};
    for (size_t i = 0; i < sizeof(ptrs) / sizeof(ptrs[0]); i++) {
        PyMem_Free(*ptrs[i]);
        *ptrs[i] = NULL; /* a failed re-initialisation must not free them again */
    }
    for (Py_ssize_t i = 0; i < self->n_buckets; i++)
        PyMem_Free(self->buckets[i].data);
    PyMem_Free(self->buckets);
    self->buckets = NULL;
    self->n_buckets = 0;
}

static void Exploration_dealloc(Exploration *self) {
    free_all(self);
    Py_TYPE(self)->tp_free((PyObject *)self);
}

static void *alloc(Py_ssize_t n, size_t size) {
    void *p = PyMem_Calloc(n > 0 ? (size_t)n : 1, size);
    if (p == NULL)
        PyErr_NoMemory();
    return p;
}

/* Flatten a sequence of int sequences into CSR form; checks each int is in [0, bound). */
static int flatten(PyObject *seq, Py_ssize_t n, Py_ssize_t bound, Py_ssize_t **start, int **data,
                   const char *what) {
    Py_ssize_t total = 0;
    *start = alloc(n + 1, sizeof(Py_ssize_t));
    if (*start == NULL)
        return -1;
    for (Py_ssize_t i = 0; i < n; i++) {
        Py_ssize_t k = PySequence_Size(PySequence_Fast_GET_ITEM(seq, i));
        if (k < 0)
            return -1;
        total += k;
    }
    *data = alloc(total, sizeof(int));
    if (*data == NULL)
        return -1;
    Py_ssize_t pos = 0;
    for (Py_ssize_t i = 0; i < n; i++) {
        (*start)[i] = pos;
        PyObject *row = PySequence_Fast(PySequence_Fast_GET_ITEM(seq, i), what);
        if (row == NULL)
            return -1;
        for (Py_ssize_t j = 0; j < PySequence_Fast_GET_SIZE(row); j++) {
            long v = PyLong_AsLong(PySequence_Fast_GET_ITEM(row, j));
            if (v == -1 && PyErr_Occurred()) {
                Py_DECREF(row);
                return -1;
            }
            if (v < 0 || v >= bound) {
                Py_DECREF(row);
                PyErr_Format(PyExc_ValueError, "%s: index %ld out of range", what, v);
                return -1;
            }
            (*data)[pos++] = (int)v;
        }
        Py_DECREF(row);
    }
    (*start)[n] = pos;
    return 0;
}

/* Per fact, the operators requiring it (operator order), split by precondition count; an
 * axiom (step 0) is always among the "multi" ones, whatever its count. */
static int build_required_by(Exploration *self) {
    Py_ssize_t nf = self->n_facts, no = self->n_ops;
    Py_ssize_t total = self->pre_start[no];
    Py_ssize_t *count = alloc(nf + 1, sizeof(Py_ssize_t));
    Py_ssize_t *n_single = alloc(nf + 1, sizeof(Py_ssize_t));
    if (count == NULL || n_single == NULL) {
        PyMem_Free(count);
        PyMem_Free(n_single);
        return -1;
    }
    for (Py_ssize_t o = 0; o < no; o++) {
        int single = self->pre_start[o + 1] - self->pre_start[o] == 1 && self->step[o];
        for (Py_ssize_t k = self->pre_start[o]; k < self->pre_start[o + 1]; k++) {
            count[self->pre[k]]++;
            if (single)
                n_single[self->pre[k]]++;
        }
    }
    self->required_start = alloc(nf + 1, sizeof(Py_ssize_t));
    self->single_start = alloc(nf + 1, sizeof(Py_ssize_t));
    self->multi_start = alloc(nf + 1, sizeof(Py_ssize_t));
    self->required = alloc(total, sizeof(int));
    self->single = alloc(total, sizeof(int));
    self->multi = alloc(total, sizeof(int));
    if (!self->required_start || !self->single_start || !self->multi_start || !self->required ||
        !self->single || !self->multi) {
        PyMem_Free(count);
        PyMem_Free(n_single);
        return -1;
    }
    Py_ssize_t r = 0, s = 0, m = 0;
    for (Py_ssize_t f = 0; f < nf; f++) {
        self->required_start[f] = r;
        self->single_start[f] = s;
        self->multi_start[f] = m;
        r += count[f];
        s += n_single[f];
        m += count[f] - n_single[f];
    }
    self->required_start[nf] = r;
    self->single_start[nf] = s;
    self->multi_start[nf] = m;
    memset(count, 0, (size_t)(nf + 1) * sizeof(Py_ssize_t));
    memset(n_single, 0, (size_t)(nf + 1) * sizeof(Py_ssize_t));
    for (Py_ssize_t o = 0; o < no; o++) {
        int single = self->pre_start[o + 1] - self->pre_start[o] == 1 && self->step[o];
        for (Py_ssize_t k = self->pre_start[o]; k < self->pre_start[o + 1]; k++) {
            int f = self->pre[k];
            self->required[self->required_start[f] + count[f]] = (int)o;
            if (single)
                self->single[self->single_start[f] + n_single[f]++] = (int)o;
            else
                self->multi[self->multi_start[f] + (count[f] - n_single[f])] = (int)o;
            count[f]++;
        }
    }
    PyMem_Free(count);
    PyMem_Free(n_single);
    return 0;
}

/* Read a sequence of n ints in [lo, hi] into ints (or chars). */
static int read_ints(PyObject *seq, Py_ssize_t n, long lo, long hi, int *ints, char *chars, const char *what) {
    PyObject *fast = PySequence_Fast(seq, "a sequence is required");
    if (fast == NULL)
        return -1;
    if (PySequence_Fast_GET_SIZE(fast) != n) {
        PyErr_Format(PyExc_ValueError, "%s: one value per operator is required", what);
        Py_DECREF(fast);
        return -1;
    }
    for (Py_ssize_t i = 0; i < n; i++) {
        long v = PyLong_AsLong(PySequence_Fast_GET_ITEM(fast, i));
        if (v == -1 && PyErr_Occurred()) {
            Py_DECREF(fast);
            return -1;
        }
        if (v < lo || v > hi) {
            PyErr_Format(PyExc_ValueError, "%s: value %ld out of range", what, v);
            Py_DECREF(fast);
            return -1;
        }
        if (ints)
            ints[i] = (int)v;
        else
            chars[i] = (char)v;
    }
    Py_DECREF(fast);
    return 0;
}

static int Exploration_init(Exploration *self, PyObject *args, PyObject *kwds) {
    static char *kwlist[] = {"n_atoms", "negated", "pre", "add", "members", "goal_facts",
                             "n_extra", "step", "group", NULL};
    Py_ssize_t n_atoms, n_extra = 0;
    PyObject *negated, *pre, *add, *members, *goals, *step = Py_None, *group = Py_None;
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "nOOOOO|nOO", kwlist, &n_atoms, &negated, &pre, &add,
                                     &members, &goals, &n_extra, &step, &group))
        return -1;
    if (n_extra < 0) {
        PyErr_SetString(PyExc_ValueError, "n_extra must not be negative");
        return -1;
    }
    free_all(self);
    PyObject *fast[5] = {NULL, NULL, NULL, NULL, NULL};
    PyObject *inputs[5] = {negated, pre, add, members, goals};
    int rc = -1;
    for (int i = 0; i < 5; i++)
        if ((fast[i] = PySequence_Fast(inputs[i], "a sequence is required")) == NULL)
            goto done;
    negated = fast[0], pre = fast[1], add = fast[2], members = fast[3], goals = fast[4];
    self->n_atoms = n_atoms;
    self->n_negated = PySequence_Fast_GET_SIZE(negated);
    self->n_facts = n_atoms + self->n_negated + n_extra;
    self->n_ops = PySequence_Fast_GET_SIZE(pre);
    self->n_bytes = n_atoms > 0 ? (n_atoms + 7) / 8 : 1;
    if (PySequence_Fast_GET_SIZE(add) != self->n_ops || PySequence_Fast_GET_SIZE(members) != self->n_ops) {
        PyErr_SetString(PyExc_ValueError, "pre, add and members differ in length");
        goto done;
    }
    Py_ssize_t nf = self->n_facts, no = self->n_ops;
    self->negated_atom = alloc(self->n_negated, sizeof(int));
    self->negated_fact = alloc(self->n_negated, sizeof(int));
    if (!self->negated_atom || !self->negated_fact)
        goto done;
    for (Py_ssize_t k = 0; k < self->n_negated; k++) {
        int atom, fact;
        if (!PyArg_ParseTuple(PySequence_Fast_GET_ITEM(negated, k), "ii", &atom, &fact))
            goto done;
        if (atom < 0 || atom >= n_atoms || fact < n_atoms || fact >= nf) {
            PyErr_SetString(PyExc_ValueError, "negated: index out of range");
            goto done;
        }
        self->negated_atom[k] = atom;
        self->negated_fact[k] = fact;
    }
    Py_ssize_t total_members;
    if (flatten(pre, no, nf, &self->pre_start, &self->pre, "pre") < 0 ||
        flatten(add, no, nf, &self->add_start, &self->add, "add") < 0 ||
        flatten(members, no, INT32_MAX, &self->member_start, &self->members, "members") < 0)
        goto done;
    total_members = self->member_start[no];
    self->step = alloc(no, 1);
    if (!self->step)
        goto done;
    memset(self->step, 1, (size_t)no);
    if (step != Py_None && read_ints(step, no, 0, 1, NULL, self->step, "step") < 0)
        goto done;
    self->n_groups = 0;
    if (group != Py_None) {
        self->group = alloc(no, sizeof(int));
        if (!self->group || read_ints(group, no, -1, INT32_MAX - 1, self->group, NULL, "group") < 0)
            goto done;
        for (Py_ssize_t o = 0; o < no; o++)
            if (self->group[o] + 1 > self->n_groups)
                self->n_groups = self->group[o] + 1;
        self->group_mark = alloc(self->n_groups, sizeof(unsigned int));
        if (!self->group_mark)
            goto done;
    }
    if (build_required_by(self) < 0)
        goto done;
    self->n_goals = PySequence_Fast_GET_SIZE(goals);
    self->goals = alloc(self->n_goals, sizeof(int));
    self->is_goal = alloc(nf, 1);
    if (!self->goals || !self->is_goal)
        goto done;
    for (Py_ssize_t k = 0; k < self->n_goals; k++) {
        long g = PyLong_AsLong(PySequence_Fast_GET_ITEM(goals, k));
        if (g == -1 && PyErr_Occurred())
            goto done;
        if (g < 0 || g >= nf) {
            PyErr_SetString(PyExc_ValueError, "goal_facts: index out of range");
            goto done;
        }
        self->goals[k] = (int)g;
        self->is_goal[g] = 1;
    }
    self->pending_init = alloc(no, sizeof(int64_t));
    self->free_ops = alloc(no, sizeof(int));
    if (!self->pending_init || !self->free_ops)
        goto done;
    self->n_free = 0;
    for (Py_ssize_t o = 0; o < no; o++) {
        Py_ssize_t len = self->pre_start[o + 1] - self->pre_start[o];
        self->pending_init[o] = -PRE_WEIGHT * (int64_t)len - !self->step[o];
        if (!len)
            self->free_ops[self->n_free++] = (int)o;
    }
    self->dist = alloc(nf, sizeof(int64_t));
    self->pending = alloc(no, sizeof(int64_t));
    self->supporter = alloc(nf, sizeof(int));
    self->facts = alloc(nf, sizeof(int));
    self->stack = alloc(nf, sizeof(int));
    self->preferred = alloc(total_members, sizeof(int));
    self->unsat = alloc(no, sizeof(int));
    self->fire = alloc(no, sizeof(int));
    self->queue = alloc(nf, sizeof(int));
    self->reached = alloc(nf, 1);
    self->op_mark = alloc(no, sizeof(unsigned int));
    self->fact_mark = alloc(nf, sizeof(unsigned int));
    self->plan = alloc(no, sizeof(int64_t));
    self->plan_ops = alloc(no, sizeof(int));
    self->plan_sorted = alloc(no, sizeof(int));
    if (!self->plan || !self->plan_ops || !self->plan_sorted || !self->dist || !self->pending ||
        !self->supporter || !self->facts || !self->stack ||
        !self->preferred || !self->unsat || !self->fire || !self->queue || !self->reached ||
        !self->op_mark || !self->fact_mark)
        goto done;
    self->stamp = 0;
    rc = 0;
done:
    for (int i = 0; i < 5; i++)
        Py_XDECREF(fast[i]);
    return rc;
}

/* The relaxed facts of a state given as little-endian bytes: atoms, then "not" facts. */
static Py_ssize_t state_facts(Exploration *self, PyObject *state) {
    char *buf;
    Py_ssize_t len;
    if (PyBytes_AsStringAndSize(state, &buf, &len) < 0)
        return -1;
    if (len != self->n_bytes) {
        PyErr_Format(PyExc_ValueError, "state must be %zd bytes, got %zd", self->n_bytes, len);
        return -1;
    }
    const unsigned char *bytes = (const unsigned char *)buf;
    Py_ssize_t n = 0;
    for (Py_ssize_t j = 0; j < len; j++) {
        unsigned int b = bytes[j];
        for (int i = 0; b; i++, b >>= 1) {
            if (!(b & 1))
                continue;
            Py_ssize_t atom = 8 * j + i;
            if (atom >= self->n_atoms) {
                PyErr_SetString(PyExc_ValueError, "state has a bit beyond the task's atoms");
                return -1;
            }
            self->facts[n++] = (int)atom;
        }
    }
    for (Py_ssize_t k = 0; k < self->n_negated; k++) {
        int atom = self->negated_atom[k];
        if (!(bytes[atom >> 3] >> (atom & 7) & 1))
            self->facts[n++] = self->negated_fact[k];
    }
    return n;
}

static int push(Exploration *self, int64_t cost, Py_ssize_t *used, int fact) {
    if (cost >= self->n_buckets) {
        Py_ssize_t n = self->n_buckets ? self->n_buckets : 16;
        while (n <= cost)
            n *= 2;
        Stack *grown = PyMem_Realloc(self->buckets, (size_t)n * sizeof(Stack));
        if (grown == NULL) {
            PyErr_NoMemory();
            return -1;
        }
        memset(grown + self->n_buckets, 0, (size_t)(n - self->n_buckets) * sizeof(Stack));
        self->buckets = grown;
        self->n_buckets = n;
    }
    Stack *s = &self->buckets[cost];
    if (cost >= *used) {
        for (Py_ssize_t i = *used; i <= cost; i++)
            self->buckets[i].len = 0;
        *used = (Py_ssize_t)cost + 1;
    }
    if (s->len == s->cap) {
        Py_ssize_t cap = s->cap ? 2 * s->cap : 64;
        int *data = PyMem_Realloc(s->data, (size_t)cap * sizeof(int));
        if (data == NULL) {
            PyErr_NoMemory();
            return -1;
        }
        s->data = data;
        s->cap = cap;
    }
    s->data[s->len++] = fact;
    return 0;
}

static unsigned int next_stamp(Exploration *self) {
    if (++self->stamp == 0) {
        memset(self->op_mark, 0, (size_t)self->n_ops * sizeof(unsigned int));
        memset(self->fact_mark, 0, (size_t)self->n_facts * sizeof(unsigned int));
        if (self->group_mark)
            memset(self->group_mark, 0, (size_t)self->n_groups * sizeof(unsigned int));
        self->stamp = 1;
    }
    return self->stamp;
}

static int cmp_int(const void *a, const void *b) {
    int x = *(const int *)a, y = *(const int *)b;
    return (x > y) - (x < y);
}

static int cmp_int64(const void *a, const void *b) {
    int64_t x = *(const int64_t *)a, y = *(const int64_t *)b;
    return (x > y) - (x < y);
}

/* A list of Python ints from a C array. */
static PyObject *int_list(const int *values, Py_ssize_t n) {
    PyObject *list = PyList_New(n);
    if (list == NULL)
        return NULL;
    for (Py_ssize_t k = 0; k < n; k++) {
        PyObject *v = PyLong_FromLong(values[k]);
        if (v == NULL) {
            Py_DECREF(list);
            return NULL;
        }
        PyList_SET_ITEM(list, k, v);
    }
    return list;
}

/* Mark the relaxed plan backwards from the goals: its size, the helpful actions, and its
 * operators in level order (the distance of the fact each supports, then extraction order). */
static PyObject *extract(Exploration *self) {
    unsigned int stamp = next_stamp(self);
    int64_t *dist = self->dist;
    Py_ssize_t top = 0, n_pref = 0, n_plan = 0;
    long h = 0;
    for (Py_ssize_t k = 0; k < self->n_goals; k++) {
        int g = self->goals[k];
        if (dist[g] > 0) {
            self->stack[top++] = g;
            self->fact_mark[g] = stamp;
        }
    }
    while (top) {
        int f = self->stack[--top];
        int o = self->supporter[f];
        if (self->op_mark[o] == stamp)
            continue;
        self->op_mark[o] = stamp;
        self->plan[n_plan] = (dist[f] < INT32_MAX ? dist[f] : INT32_MAX) << 32 | n_plan;
        self->plan_ops[n_plan++] = o;
        if (!self->group)
            h++;
        else {
            int g = self->group[o];
            if (g >= 0 && self->group_mark[g] != stamp) {
                self->group_mark[g] = stamp;
                h++;
            }
        }
        int applicable = 1;
        for (Py_ssize_t k = self->pre_start[o]; k < self->pre_start[o + 1]; k++) {
            int p = self->pre[k];
            if (dist[p] > 0) {
                applicable = 0;
                if (self->fact_mark[p] != stamp) {
                    self->fact_mark[p] = stamp;
                    self->stack[top++] = p;
                }
            }
        }
        if (applicable)
            for (Py_ssize_t k = self->member_start[o]; k < self->member_start[o + 1]; k++)
                self->preferred[n_pref++] = self->members[k];
    }
    qsort(self->preferred, (size_t)n_pref, sizeof(int), cmp_int);
    qsort(self->plan, (size_t)n_plan, sizeof(int64_t), cmp_int64);
    for (Py_ssize_t k = 0; k < n_plan; k++)
        self->plan_sorted[k] = self->plan_ops[self->plan[k] & 0xffffffff];
    PyObject *preferred = int_list(self->preferred, n_pref);
    PyObject *plan = preferred ? int_list(self->plan_sorted, n_plan) : NULL;
    if (plan == NULL) {
        Py_XDECREF(preferred);
        return NULL;
    }
    return Py_BuildValue("(lNN)", h, preferred, plan);
}

static PyObject *Exploration_ff(Exploration *self, PyObject *state) {
    if (self->dist == NULL) {
        PyErr_SetString(PyExc_RuntimeError, "Exploration not initialised");
        return NULL;
    }
    Py_ssize_t n_init = state_facts(self, state);
    if (n_init < 0)
        return NULL;
    int64_t *dist = self->dist, *pending = self->pending;
    int *supporter = self->supporter;
    for (Py_ssize_t f = 0; f < self->n_facts; f++)
        dist[f] = UNREACHED;
    for (Py_ssize_t k = 0; k < n_init; k++)
        dist[self->facts[k]] = 0;
    Py_ssize_t goals_true = 0;
    for (Py_ssize_t k = 0; k < self->n_goals; k++)
        goals_true += dist[self->goals[k]] == 0;
    if (goals_true == self->n_goals)
        return Py_BuildValue("(iNN)", 0, PyList_New(0), PyList_New(0));
    memcpy(pending, self->pending_init, (size_t)self->n_ops * sizeof(int64_t));
    Py_ssize_t used = 0, goals_left = self->n_goals;
    for (Py_ssize_t k = 0; k < n_init; k++)
        if (push(self, 0, &used, self->facts[k]) < 0)
            return NULL;
    for (Py_ssize_t i = 0; i < self->n_free; i++) {
        int o = self->free_ops[i];
        int64_t c = self->step[o];
        for (Py_ssize_t k = self->add_start[o]; k < self->add_start[o + 1]; k++) {
            int b = self->add[k];
            if (dist[b] > c) {
                dist[b] = c;
                supporter[b] = o;
                if (push(self, c, &used, b) < 0)
                    return NULL;
            }
        }
    }
    for (int64_t cost = 0; cost < used; cost++) {
        while (self->buckets[cost].len) {
            Stack *bucket = &self->buckets[cost]; /* re-read: push may move the buckets */
            int a = bucket->data[--bucket->len];
            if (dist[a] != cost)
                continue;
            if (self->is_goal[a] && !--goals_left)
                return extract(self);
            int64_t nxt = cost + 1;
            for (Py_ssize_t i = self->single_start[a]; i < self->single_start[a + 1]; i++) {
                int o = self->single[i];
                for (Py_ssize_t k = self->add_start[o]; k < self->add_start[o + 1]; k++) {
                    int b = self->add[k];
                    if (nxt < dist[b]) {
                        dist[b] = nxt;
                        supporter[b] = o;
                        if (push(self, nxt, &used, b) < 0)
                            return NULL;
                    }
                }
            }
            int64_t step = cost + PRE_WEIGHT;
            for (Py_ssize_t i = self->multi_start[a]; i < self->multi_start[a + 1]; i++) {
                int o = self->multi[i];
                int64_t total = pending[o] + step;
                pending[o] = total;
                if (total >= FIRES) { /* the last precondition (axioms: one below the sum) */
                    total += 1;
                    for (Py_ssize_t k = self->add_start[o]; k < self->add_start[o + 1]; k++) {
                        int b = self->add[k];
                        if (total < dist[b]) {
                            dist[b] = total;
                            supporter[b] = o;
                            if (push(self, total, &used, b) < 0)
                                return NULL;
                        }
                    }
                }
            }
        }
    }
    return Py_BuildValue("(dNN)", Py_HUGE_VAL, PyList_New(0), PyList_New(0));
}

/* The achievers of ``fact`` reachable without reaching it (landmarks._first_achievers). */
static PyObject *Exploration_first_achievers(Exploration *self, PyObject *args) {
    PyObject *init, *achievers_obj;
    int fact;
    if (!PyArg_ParseTuple(args, "OiO", &init, &fact, &achievers_obj))
        return NULL;
    if (fact < 0 || fact >= self->n_facts) {
        PyErr_SetString(PyExc_ValueError, "fact out of range");
        return NULL;
    }
    PyObject *init_fast = PySequence_Fast(init, "init facts must be a sequence");
    if (init_fast == NULL)
        return NULL;
    PyObject *ach = PySequence_Fast(achievers_obj, "achievers must be a sequence");
    if (ach == NULL) {
        Py_DECREF(init_fast);
        return NULL;
    }
    PyObject *result = NULL;
    int *unsat = self->unsat, *fire = self->fire, *queue = self->queue;
    char *reached = self->reached;
    Py_ssize_t n_ach = PySequence_Fast_GET_SIZE(ach);
    int *achievers = alloc(n_ach, sizeof(int));
    if (achievers == NULL)
        goto done;
    memset(reached, 0, (size_t)self->n_facts);
    for (Py_ssize_t o = 0; o < self->n_ops; o++)
        unsat[o] = (int)(self->pre_start[o + 1] - self->pre_start[o]);
    long waiting = 0;
    for (Py_ssize_t k = 0; k < n_ach; k++) {
        long o = PyLong_AsLong(PySequence_Fast_GET_ITEM(ach, k));
        if (o == -1 && PyErr_Occurred())
            goto done;
        if (o < 0 || o >= self->n_ops) {
            PyErr_SetString(PyExc_ValueError, "achiever out of range");
            goto done;
        }
        achievers[k] = (int)o;
        waiting += unsat[o] != 0;
    }
    Py_ssize_t n_queue = 0, n_fire = 0;
    for (Py_ssize_t k = 0; k < PySequence_Fast_GET_SIZE(init_fast); k++) {
        long f = PyLong_AsLong(PySequence_Fast_GET_ITEM(init_fast, k));
        if (f == -1 && PyErr_Occurred())
            goto done;
        if (f < 0 || f >= self->n_facts) {
            PyErr_SetString(PyExc_ValueError, "init fact out of range");
            goto done;
        }
        if (f != fact) {
            queue[n_queue++] = (int)f;
            reached[f] = 1;
        }
    }
    for (Py_ssize_t i = 0; i < self->n_free; i++)
        fire[n_fire++] = self->free_ops[i];
    /* layer by layer: fire operators, then count down the requirers of the new facts */
    while ((n_queue || n_fire) && waiting) {
        for (Py_ssize_t i = 0; i < n_fire; i++) {
            int o = fire[i];
            int adds_fact = 0;
            for (Py_ssize_t k = self->add_start[o]; k < self->add_start[o + 1]; k++)
                adds_fact |= self->add[k] == fact;
            if (adds_fact) {
                waiting--;
                continue;
            }
            for (Py_ssize_t k = self->add_start[o]; k < self->add_start[o + 1]; k++) {
                int b = self->add[k];
                if (!reached[b]) {
                    reached[b] = 1;
                    queue[n_queue++] = b;
                }
            }
        }
        n_fire = 0;
        /* queue holds this layer's facts; fired operators of the next layer go to fire */
        for (Py_ssize_t i = 0; i < n_queue; i++) {
            int f = queue[i];
            for (Py_ssize_t k = self->required_start[f]; k < self->required_start[f + 1]; k++) {
                int o = self->required[k];
                if (!--unsat[o])
                    fire[n_fire++] = o;
            }
        }
        n_queue = 0;
    }
    result = PyList_New(0);
    if (result == NULL)
        goto done;
    for (Py_ssize_t k = 0; k < n_ach; k++) {
        if (unsat[achievers[k]])
            continue;
        PyObject *v = PyLong_FromLong(achievers[k]);
        if (v == NULL || PyList_Append(result, v) < 0) {
            Py_XDECREF(v);
            Py_CLEAR(result);
            goto done;
        }
        Py_DECREF(v);
    }
done:
    PyMem_Free(achievers);
    Py_DECREF(init_fast);
    Py_DECREF(ach);
    return result;
}

static PyMethodDef Exploration_methods[] = {
    {"ff", (PyCFunction)Exploration_ff, METH_O,
     "ff(state_bytes) -> (h, preferred, plan): hFF of a state (little-endian atom bytes), its "
     "helpful actions (sorted) and its relaxed plan's operators in level order; h is 0 in goal "
     "states and inf where the goal is unreachable (both lists empty)."},
    {"first_achievers", (PyCFunction)Exploration_first_achievers, METH_VARARGS,
     "first_achievers(init_facts, fact, achievers) -> the achievers of fact that are "
     "relaxed-reachable from init_facts without reaching fact."},
    {NULL, NULL, 0, NULL},
};

static PyTypeObject ExplorationType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "sct_search._relaxed.Exploration",
    .tp_doc = "Exploration(n_atoms, negated, pre, add, members, goal_facts, n_extra=0, step=None, "
              "group=None): native hFF over relaxed operators; n_extra facts beyond the atoms and "
              "\"not\" facts, per operator hadd's step (0 or 1; None: all 1) and the group hFF "
              "counts it as (-1: not counted; None: each operator its own).",
    .tp_basicsize = sizeof(Exploration),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_new = PyType_GenericNew,
    .tp_init = (initproc)Exploration_init,
    .tp_dealloc = (destructor)Exploration_dealloc,
    .tp_methods = Exploration_methods,
};

/* ---------------------------------------------------------------------------------------
 * Successors: the applicable operators of a state (sct_sdk.grounding.SuccessorGenerator's
 * trie over positive preconditions, most shared atom first, negative preconditions checked
 * at the leaves) and the relaxed-plan lookahead of a STRIPS task (lookahead.py), over the
 * task's real operators.  Results are those of the Python code: applicable operators sorted
 * by index, the lookahead's (operator, state) steps in the same order.
 */

typedef struct {
    PyObject_HEAD
    Py_ssize_t n_atoms, n_bytes, n_ops, n_relaxed, n_nodes;
    Py_ssize_t *pre_start, *neg_start, *add_start, *del_start, *member_start;
    int *pre, *neg, *add, *del, *members;
    int *sorted_ops;                 /* operators in trie order; node n ends ops [op_lo[n], op_hi[n]) */
    Py_ssize_t *op_lo, *op_hi, *child_start; /* child_start: n_nodes + 1 */
    int *child_atom, *child_node;
    int *out, *stack, *pending;
    unsigned char *work, *before;
} Successors;

static void Successors_free(Successors *self) {
    void **ptrs[] = {(void **)&self->pre_start, (void **)&self->neg_start, (void **)&self->add_start,
                     (void **)&self->del_start, (void **)&self->member_start, (void **)&self->pre,
                     (void **)&self->neg, (void **)&self->add, (void **)&self->del, (void **)&self->members,
                     (void **)&self->sorted_ops, (void **)&self->op_lo, (void **)&self->op_hi,
                     (void **)&self->child_start, (void **)&self->child_atom, (void **)&self->child_node,
                     (void **)&self->out, (void **)&self->stack, (void **)&self->pending,
                     (void **)&self->work, (void **)&self->before};
    for (size_t i = 0; i < sizeof(ptrs) / sizeof(ptrs[0]); i++) {
        PyMem_Free(*ptrs[i]);
        *ptrs[i] = NULL;
    }
    self->n_nodes = 0;
}

static void Successors_dealloc(Successors *self) {
    Successors_free(self);
    Py_TYPE(self)->tp_free((PyObject *)self);
}

/* The set bits of a non-negative int (an atom mask) below n_atoms, appended to CSR data. */
static int mask_bits(PyObject *mask, Py_ssize_t n_atoms, unsigned char *buf, Py_ssize_t n_bytes, int *data,
                     Py_ssize_t *pos) {
    if (!PyLong_Check(mask)) {
        PyErr_SetString(PyExc_TypeError, "masks must be ints");
        return -1;
    }
    int zero = PyObject_Not(mask);
    if (zero < 0)
        return -1;
    if (zero)
        return 0;
    if (_PyLong_AsByteArray((PyLongObject *)mask, buf, (size_t)n_bytes, 1, 0) < 0)
        return -1;
    for (Py_ssize_t j = 0; j < n_bytes; j++) {
        unsigned int b = buf[j];
        for (int i = 0; b; i++, b >>= 1)
            if (b & 1) {
                Py_ssize_t atom = 8 * j + i;
                if (atom >= n_atoms) {
                    PyErr_SetString(PyExc_ValueError, "mask has a bit beyond the task's atoms");
                    return -1;
                }
                data[(*pos)++] = (int)atom;
            }
    }
    return 0;
}

/* CSR atom lists from a sequence of atom masks. */
static int flatten_masks(PyObject *seq, Py_ssize_t n, Py_ssize_t n_atoms, Py_ssize_t n_bytes, Py_ssize_t **start,
                         int **data) {
    unsigned char *buf = alloc(n_bytes, 1);
    *start = alloc(n + 1, sizeof(Py_ssize_t));
    if (buf == NULL || *start == NULL) {
        PyMem_Free(buf);
        return -1;
    }
    Py_ssize_t cap = 64, pos = 0;
    *data = alloc(cap, sizeof(int));
    if (*data == NULL) {
        PyMem_Free(buf);
        return -1;
    }
    for (Py_ssize_t i = 0; i < n; i++) {
        (*start)[i] = pos;
        if (cap - pos < n_atoms) { /* room for every atom of one mask */
            Py_ssize_t grown_cap = 2 * cap > pos + n_atoms ? 2 * cap : pos + n_atoms;
            int *grown = PyMem_Realloc(*data, (size_t)grown_cap * sizeof(int));
            if (grown == NULL) {
                PyErr_NoMemory();
                PyMem_Free(buf);
                return -1;
            }
            *data = grown;
            cap = grown_cap;
        }
        if (mask_bits(PySequence_Fast_GET_ITEM(seq, i), n_atoms, buf, n_bytes, *data, &pos) < 0) {
            PyMem_Free(buf);
            return -1;
        }
    }
    (*start)[n] = pos;
    PyMem_Free(buf);
    return 0;
}

/* qsort context for the trie order (the GIL serialises callers) */
static const Py_ssize_t *trie_pre_start;
static const int *trie_pre;

static int cmp_pre_seq(const void *a, const void *b) {
    int x = *(const int *)a, y = *(const int *)b;
    Py_ssize_t i = trie_pre_start[x], ie = trie_pre_start[x + 1], j = trie_pre_start[y], je = trie_pre_start[y + 1];
    for (; i < ie && j < je; i++, j++)
        if (trie_pre[i] != trie_pre[j])
            return trie_pre[i] < trie_pre[j] ? -1 : 1;
    if ((i < ie) != (j < je))
        return i < ie ? 1 : -1; /* a prefix first */
    return (x > y) - (x < y);
}

static Py_ssize_t *rank_of_atom; /* build_trie's: per atom its rank (most shared first) */
static const Py_ssize_t *atom_count_ctx; /* sort context: per atom, how many operators need it */

static int cmp_atoms_by_count(const void *a, const void *b) {
    int x = *(const int *)a, y = *(const int *)b;
    if (atom_count_ctx[x] != atom_count_ctx[y])
        return atom_count_ctx[x] > atom_count_ctx[y] ? -1 : 1;
    return (x > y) - (x < y);
}

static int build_trie(Successors *self) {
    Py_ssize_t na = self->n_atoms, no = self->n_ops, total = self->pre_start[no];
    Py_ssize_t *count = alloc(na, sizeof(Py_ssize_t));
    int *order = alloc(na, sizeof(int));
    rank_of_atom = alloc(na, sizeof(Py_ssize_t));
    int *ranked = alloc(total, sizeof(int)); /* per operator, its atoms as ranks, sorted */
    Py_ssize_t *queue_lo = alloc(total + 1, sizeof(Py_ssize_t)), *queue_hi = alloc(total + 1, sizeof(Py_ssize_t));
    Py_ssize_t *queue_depth = alloc(total + 1, sizeof(Py_ssize_t));
    int rc = -1;
    if (!count || !order || !rank_of_atom || !ranked || !queue_lo || !queue_hi || !queue_depth)
        goto done;
    for (Py_ssize_t k = 0; k < total; k++)
        count[self->pre[k]]++;
    for (Py_ssize_t a = 0; a < na; a++)
        order[a] = (int)a;
    atom_count_ctx = count;
    qsort(order, (size_t)na, sizeof(int), cmp_atoms_by_count);
    for (Py_ssize_t r = 0; r < na; r++)
        rank_of_atom[order[r]] = r;
    for (Py_ssize_t k = 0; k < total; k++)
        ranked[k] = (int)rank_of_atom[self->pre[k]];
    for (Py_ssize_t o = 0; o < no; o++)
        qsort(ranked + self->pre_start[o], (size_t)(self->pre_start[o + 1] - self->pre_start[o]), sizeof(int),
              cmp_int);
    self->sorted_ops = alloc(no, sizeof(int));
    self->op_lo = alloc(total + 1, sizeof(Py_ssize_t));
    self->op_hi = alloc(total + 1, sizeof(Py_ssize_t));
    self->child_start = alloc(total + 2, sizeof(Py_ssize_t));
    self->child_atom = alloc(total, sizeof(int));
    self->child_node = alloc(total, sizeof(int));
    self->stack = alloc(total + 1, sizeof(int));
    if (!self->sorted_ops || !self->op_lo || !self->op_hi || !self->child_start || !self->child_atom ||
        !self->child_node || !self->stack)
        goto done;
    for (Py_ssize_t o = 0; o < no; o++)
        self->sorted_ops[o] = (int)o;
    trie_pre_start = self->pre_start;
    trie_pre = ranked;
    qsort(self->sorted_ops, (size_t)no, sizeof(int), cmp_pre_seq);
    /* breadth first: node ids in the order their parents list them, children contiguous */
    Py_ssize_t n_nodes = 1, n_children = 0;
    queue_lo[0] = 0, queue_hi[0] = no, queue_depth[0] = 0;
    for (Py_ssize_t node = 0; node < n_nodes; node++) {
        Py_ssize_t lo = queue_lo[node], hi = queue_hi[node], depth = queue_depth[node];
        Py_ssize_t i = lo;
        while (i < hi && self->pre_start[self->sorted_ops[i] + 1] - self->pre_start[self->sorted_ops[i]] == depth)
            i++;
        self->op_lo[node] = lo;
        self->op_hi[node] = i;
        self->child_start[node] = n_children;
        while (i < hi) {
            int r = ranked[self->pre_start[self->sorted_ops[i]] + depth];
            Py_ssize_t j = i + 1;
            while (j < hi && ranked[self->pre_start[self->sorted_ops[j]] + depth] == r)
                j++;
            self->child_atom[n_children] = order[r];
            self->child_node[n_children++] = (int)n_nodes;
            queue_lo[n_nodes] = i, queue_hi[n_nodes] = j, queue_depth[n_nodes] = depth + 1;
            n_nodes++;
            i = j;
        }
    }
    self->child_start[n_nodes] = n_children;
    self->n_nodes = n_nodes;
    rc = 0;
done:
    PyMem_Free(count);
    PyMem_Free(order);
    PyMem_Free(rank_of_atom);
    rank_of_atom = NULL;
    PyMem_Free(ranked);
    PyMem_Free(queue_lo);
    PyMem_Free(queue_hi);
    PyMem_Free(queue_depth);
    return rc;
}

static int Successors_init(Successors *self, PyObject *args, PyObject *kwds) {
    static char *kwlist[] = {"n_atoms", "pre_atoms", "neg", "add_atoms", "delete", "members", NULL};
    Py_ssize_t n_atoms;
    PyObject *pre, *neg, *add, *del, *members;
    if (!PyArg_ParseTupleAndKeywords(args, kwds, "nOOOOO", kwlist, &n_atoms, &pre, &neg, &add, &del, &members))
        return -1;
    if (n_atoms < 0) {
        PyErr_SetString(PyExc_ValueError, "n_atoms must not be negative");
        return -1;
    }
    Successors_free(self);
    PyObject *fast[5] = {NULL, NULL, NULL, NULL, NULL};
    PyObject *inputs[5] = {pre, neg, add, del, members};
    int rc = -1;
    for (int i = 0; i < 5; i++)
        if ((fast[i] = PySequence_Fast(inputs[i], "a sequence is required")) == NULL)
            goto done;
    self->n_atoms = n_atoms;
    self->n_bytes = n_atoms > 0 ? (n_atoms + 7) / 8 : 1;
    self->n_ops = PySequence_Fast_GET_SIZE(fast[0]);
    self->n_relaxed = PySequence_Fast_GET_SIZE(fast[4]);
    if (PySequence_Fast_GET_SIZE(fast[1]) != self->n_ops || PySequence_Fast_GET_SIZE(fast[2]) != self->n_ops ||
        PySequence_Fast_GET_SIZE(fast[3]) != self->n_ops) {
        PyErr_SetString(PyExc_ValueError, "pre_atoms, neg, add_atoms and delete differ in length");
        goto done;
    }
    if (flatten(fast[0], self->n_ops, n_atoms, &self->pre_start, &self->pre, "pre_atoms") < 0 ||
        flatten(fast[2], self->n_ops, n_atoms, &self->add_start, &self->add, "add_atoms") < 0 ||
        flatten(fast[4], self->n_relaxed, self->n_ops, &self->member_start, &self->members, "members") < 0 ||
        flatten_masks(fast[1], self->n_ops, n_atoms, self->n_bytes, &self->neg_start, &self->neg) < 0 ||
        flatten_masks(fast[3], self->n_ops, n_atoms, self->n_bytes, &self->del_start, &self->del) < 0)
        goto done;
    self->out = alloc(self->n_ops, sizeof(int));
    self->pending = alloc(self->n_relaxed, sizeof(int));
    self->work = alloc(self->n_bytes, 1);
    self->before = alloc(self->n_bytes, 1);
    if (!self->out || !self->pending || !self->work || !self->before)
        goto done;
    rc = build_trie(self);
done:
    for (int i = 0; i < 5; i++)
        Py_XDECREF(fast[i]);
    return rc;
}

static const unsigned char *state_bytes(Successors *self, PyObject *state) {
    if (self->out == NULL) {
        PyErr_SetString(PyExc_RuntimeError, "Successors not initialised");
        return NULL;
    }
    if (!PyBytes_Check(state) || PyBytes_GET_SIZE(state) != self->n_bytes) {
        PyErr_Format(PyExc_ValueError, "state must be %zd bytes", self->n_bytes);
        return NULL;
    }
    return (const unsigned char *)PyBytes_AS_STRING(state);
}

#define HOLDS(bytes, atom) ((bytes)[(atom) >> 3] >> ((atom) & 7) & 1)

static inline int applies(const Successors *self, const unsigned char *s, int o, int check_pre) {
    if (check_pre)
        for (Py_ssize_t k = self->pre_start[o]; k < self->pre_start[o + 1]; k++)
            if (!HOLDS(s, self->pre[k]))
                return 0;
    for (Py_ssize_t k = self->neg_start[o]; k < self->neg_start[o + 1]; k++)
        if (HOLDS(s, self->neg[k]))
            return 0;
    return 1;
}

static PyObject *Successors_applicable(Successors *self, PyObject *state) {
    const unsigned char *s = state_bytes(self, state);
    if (s == NULL)
        return NULL;
    Py_ssize_t n_out = 0, top = 0;
    if (self->n_nodes)
        self->stack[top++] = 0;
    while (top) {
        int node = self->stack[--top];
        for (Py_ssize_t i = self->op_lo[node]; i < self->op_hi[node]; i++) {
            int o = self->sorted_ops[i];
            if (applies(self, s, o, 0))
                self->out[n_out++] = o;
        }
        for (Py_ssize_t c = self->child_start[node]; c < self->child_start[node + 1]; c++)
            if (HOLDS(s, self->child_atom[c]))
                self->stack[top++] = self->child_node[c];
    }
    qsort(self->out, (size_t)n_out, sizeof(int), cmp_int);
    return int_list(self->out, n_out);
}

static PyObject *long_from_state(const unsigned char *bytes, Py_ssize_t n) {
#if PY_VERSION_HEX >= 0x030D0000
    return PyLong_FromUnsignedNativeBytes(bytes, (size_t)n, Py_ASNATIVEBYTES_LITTLE_ENDIAN);
#else
    return _PyLong_FromByteArray(bytes, (size_t)n, 1, 0);
#endif
}

/* lookahead.relaxed_plan_lookahead for a STRIPS task: the relaxed plan's operators (relaxed
 * ones, members given at construction) applied in level order while any applies. */
static PyObject *Successors_lookahead(Successors *self, PyObject *args) {
    PyObject *state, *plan;
    if (!PyArg_ParseTuple(args, "OO", &state, &plan))
        return NULL;
    const unsigned char *s = state_bytes(self, state);
    if (s == NULL)
        return NULL;
    PyObject *fast = PySequence_Fast(plan, "the relaxed plan must be a sequence");
    if (fast == NULL)
        return NULL;
    Py_ssize_t n = PySequence_Fast_GET_SIZE(fast);
    if (n > self->n_relaxed) {
        Py_DECREF(fast);
        PyErr_SetString(PyExc_ValueError, "relaxed plan longer than the relaxed operators");
        return NULL;
    }
    for (Py_ssize_t k = 0; k < n; k++) {
        long r = PyLong_AsLong(PySequence_Fast_GET_ITEM(fast, k));
        if (r == -1 && PyErr_Occurred()) {
            Py_DECREF(fast);
            return NULL;
        }
        if (r < 0 || r >= self->n_relaxed) {
            Py_DECREF(fast);
            PyErr_SetString(PyExc_ValueError, "relaxed operator out of range");
            return NULL;
        }
        self->pending[k] = (int)r;
    }
    Py_DECREF(fast);
    PyObject *path = PyList_New(0);
    if (path == NULL)
        return NULL;
    unsigned char *w = self->work;
    memcpy(w, s, (size_t)self->n_bytes);
    Py_ssize_t left = n;
    while (1) {
        Py_ssize_t k;
        int op = -1;
        for (k = 0; k < left && op < 0; k++) {
            int r = self->pending[k];
            for (Py_ssize_t m = self->member_start[r]; m < self->member_start[r + 1]; m++)
                if (applies(self, w, self->members[m], 1)) {
                    op = self->members[m];
                    break;
                }
        }
        if (op < 0)
            return path;
        k--; /* the loop stepped past it */
        memmove(self->pending + k, self->pending + k + 1, (size_t)(left - k - 1) * sizeof(int));
        left--;
        memcpy(self->before, w, (size_t)self->n_bytes);
        for (Py_ssize_t d = self->del_start[op]; d < self->del_start[op + 1]; d++)
            w[self->del[d] >> 3] &= (unsigned char)~(1u << (self->del[d] & 7));
        for (Py_ssize_t a = self->add_start[op]; a < self->add_start[op + 1]; a++)
            w[self->add[a] >> 3] |= (unsigned char)(1u << (self->add[a] & 7));
        if (memcmp(self->before, w, (size_t)self->n_bytes) == 0)
            continue;
        PyObject *after = long_from_state(w, self->n_bytes);
        PyObject *step = after ? Py_BuildValue("(iN)", op, after) : NULL;
        if (step == NULL || PyList_Append(path, step) < 0) {
            Py_XDECREF(step);
            Py_DECREF(path);
            return NULL;
        }
        Py_DECREF(step);
    }
}

static PyMethodDef Successors_methods[] = {
    {"applicable", (PyCFunction)Successors_applicable, METH_O,
     "applicable(state_bytes) -> the operators applicable in a state (little-endian atom bytes), sorted."},
    {"lookahead", (PyCFunction)Successors_lookahead, METH_VARARGS,
     "lookahead(state_bytes, relaxed_plan) -> [(operator, state after it), ...]: the relaxed plan's "
     "operators (relaxed ones, by their members) applied in order while any applies (STRIPS only)."},
    {NULL, NULL, 0, NULL},
};

static PyTypeObject SuccessorsType = {
    PyVarObject_HEAD_INIT(NULL, 0)
    .tp_name = "sct_search._relaxed.Successors",
    .tp_doc = "Successors(n_atoms, pre_atoms, neg, add_atoms, delete, members): applicable operators "
              "and STRIPS relaxed-plan lookahead over a compiled task's operators (neg and delete as "
              "atom masks; members: per relaxed operator, its real operators).",
    .tp_basicsize = sizeof(Successors),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_new = PyType_GenericNew,
    .tp_init = (initproc)Successors_init,
    .tp_dealloc = (destructor)Successors_dealloc,
    .tp_methods = Successors_methods,
};

static struct PyModuleDef relaxed_module = {
    PyModuleDef_HEAD_INIT,
    .m_name = "_relaxed",
    .m_doc = "Native relaxed exploration (hFF, first achievers) and successor generation.",
    .m_size = -1,
};

PyMODINIT_FUNC PyInit__relaxed(void) {
    if (PyType_Ready(&ExplorationType) < 0 || PyType_Ready(&SuccessorsType) < 0)
        return NULL;
    PyObject *m = PyModule_Create(&relaxed_module);
    if (m == NULL)
        return NULL;
    Py_INCREF(&ExplorationType);
    if (PyModule_AddObject(m, "Exploration", (PyObject *)&ExplorationType) < 0) {
        Py_DECREF(&ExplorationType);
        Py_DECREF(m);
        return NULL;
    }
    Py_INCREF(&SuccessorsType);
    if (PyModule_AddObject(m, "Successors", (PyObject *)&SuccessorsType) < 0) {
        Py_DECREF(&SuccessorsType);
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
