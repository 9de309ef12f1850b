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

static struct PyModuleDef relaxed_module = {
    PyModuleDef_HEAD_INIT,
    .m_name = "_relaxed",
    .m_doc = "Native relaxed exploration (hFF, first achievers).",
    .m_size = -1,
};

PyMODINIT_FUNC PyInit__relaxed(void) {
    if (PyType_Ready(&ExplorationType) < 0)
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
    return m;
}
