/*
 * sparse_learn.h - learning the dictionary of the shift-invariant sparse model (paper
 * sections 3.1 to 3.3.2, parameters of 5.1).  Encoder-only (sparse_learn.c).  Work in
 * progress for the sparse-model issue: not yet used by the codec.
 *
 * Objective (Eq. 4), with the fidelity term SQUARED (the Split Bregman derivation of Eq. 12
 * to 14 is for a squared L2 term; the paper's |.|_2 is read as |.|_2^2):
 *
 *     E(a, b) = sum_j |s_j - sum_i a_i^j * b_i|_2^2 + mu1 sum |a|_1 + mu2 sum_i |F b_i|_1
 *
 *   - |a|_1 is the sum of the (non-negative) activation weights of all signals;
 *   - F b_i is the orthonormal (1/sqrt(P)) DFT of b_i zero-padded to P >= L samples, and the
 *     L1 norm is over all P complex bins (a real basis has a Hermitian spectrum: the bins
 *     1..ceil(P/2)-1 count twice).  F^H F = I on the L coefficients, because F is the first L
 *     columns of a unitary P x P matrix.
 *   - P: by default the next power of two >= L (128 for L = 100).  The paper pads to the
 *     signal length l, but signals (clips) have different lengths, and |F b|_1 of a
 *     zero-padded basis grows roughly like sqrt(P): the strength of mu2 would then depend on
 *     the clip lengths.  A fixed P close to L keeps mu2 meaning the same for every data set
 *     and keeps the FFTs small; the convolution itself is computed exactly (linear, not
 *     circular) in the time domain, so P only defines the regulariser.  Set pad = l to get
 *     the paper's choice.
 *
 * Signals are given as groups (the channels of one joint in one clip): m signals of n
 * samples, row-major.  Signal j of the whole set is numbered over the groups in order, and
 * atoms[j], natoms[j] are its activations (sparse.h; the time t may be negative, samples of
 * a basis outside [0, n) are dropped, as in sisri_sparse_reconstruct).
 */
#ifndef SISR_SPARSE_LEARN_H
#define SISR_SPARSE_LEARN_H

#include <stddef.h>
#include <stdint.h>

#include "sparse.h"
#include "sparse_omp.h"

typedef struct {
    const double *s; /* s[j * n + t], j < m */
    size_t m, n;
} sparse_group;

typedef struct {
    int n_basis;        /* N, number of bases (paper: 15) */
    int len;            /* L, samples per basis (paper: 100) */
    int K;              /* bases per activation, for the activation solver (paper: 4) */
    double mu1, mu2;    /* weights of |a|_1 and |F b|_1 in Eq. 4 (paper: 1/2 and 1/2); mu1 is
                         * also the activation solver's mu1 (sparse_omp_params) */
    double lambda;      /* Split Bregman penalty (Eq. 12; paper: 1000) */
    int pad;            /* P, DFT length of the regulariser; 0 = next power of two >= len */
    int bregman_iters;  /* maximum Split Bregman iterations per basis update */
    double bregman_tol; /* stop when |u_k - u_k-1| <= tol |u_k| and |F u_k - d_k| <= tol |F u_k| */
    int iterations;     /* alternations of sisri_sparse_learn (paper: 10 to 15) */
    uint64_t seed;      /* random initialisation of the dictionary */
    size_t max_atoms;   /* activation solver: budget per group (0 = no limit) */
    double target_rms;  /* activation solver: stop at this RMS residual */
    int threads;        /* groups solved at once in the activation step (jobs.h); the result
                         * does not depend on it (each group is solved on its own) */
} sparse_learn_params;

/* The paper's values (N 15, K 4, L 100, mu1 = mu2 = 0.5, lambda 1000, 12 alternations) and
 * this implementation's choices for the rest (P = 0, 100 Bregman iterations, tol 1e-7; no
 * activation budget or target: the data's scale decides those). */
void sisri_sparse_learn_defaults(sparse_learn_params *p);

/* The terms of Eq. 4 (total = fidelity + mu1 * l1_a + mu2 * l1_fb). */
typedef struct {
    double fidelity; /* sum_j |s_j - recon_j|^2 */
    double l1_a;     /* sum of |w| over all activations */
    double l1_fb;    /* sum_i |F b_i|_1 */
    double total;
} sparse_objective_terms;

/* Eq. 4 for dictionary d and activations atoms (natoms[j] of signal j); pad as in the params
 * (0 = next power of two >= d->len).  Returns SISR_OK, SISR_E_PARAM or SISR_E_NOMEM. */
int sisri_sparse_objective(const sparse_dict *d, const sparse_group *g, size_t ng,
                     const sparse_atom *const *atoms, const size_t *natoms, double mu1,
                     double mu2, int pad, sparse_objective_terms *out);

/* A^T A, where A maps the n * len basis coefficients (index i * len + tau) to the
 * concatenated signals given the activations: built from pairs of activation entries closer
 * than len in time, without forming A.  G is (n * len)^2, full symmetric, overwritten. */
int sisri_sparse_gram(int n, int len, const sparse_group *g, size_t ng,
                const sparse_atom *const *atoms, const size_t *natoms, double *G);

/* A^T s (n * len values, overwritten). */
int sisri_sparse_atb(int n, int len, const sparse_group *g, size_t ng,
               const sparse_atom *const *atoms, const size_t *natoms, double *c);

/* Basis update (Eq. 10, solved by Split Bregman, Eq. 12 to 14) for fixed activations, from
 * the current dictionary d (warm start u_0 = b, d_0 = F b, p_0 = 0).  Iteration k:
 *
 *   u-step (Eq. 13, exact):  (A^T A + lambda/2 I) u = A^T s + lambda/2 F^H (d - p)
 *       [the minimiser of |s - A u|^2 + lambda/2 |d - F u - p|^2, using F^H F = I; A^T A +
 *        lambda/2 I is factored once by Cholesky and reused by every iteration.  lambda/2,
 *        not lambda: with the squared fidelity and the paper's lambda/2 penalty, lambda in
 *        the matrix together with the threshold mu2/lambda would converge to the minimum
 *        of |s - A u|^2 / 2 + mu2 |F u|_1, i.e. mu2 doubled]
 *   d-step (Eq. 14):         d = shrink(F u + p, mu2 / lambda), complex: the magnitude
 *                            shrinks, the phase stays
 *   p += F u - d
 *
 * The result is the last u (not normalised: see sisri_sparse_normalise).  A basis that no
 * activation uses is left as it was (Eq. 10 does not see it but through mu2, which would only
 * shrink it to zero and leave it unusable).  trace (may be NULL) receives
 * |s - A u_k|^2 + mu2 |F u_k|_1 for k = 0 (the input) .. iterations done, at most
 * bregman_iters + 1 values; *iters_done (may be NULL) the number of iterations.
 * Returns SISR_OK, SISR_E_PARAM, SISR_E_NOMEM or SISR_E_GENERIC (factorisation failed). */
int sisri_sparse_basis_update(sparse_dict *d, const sparse_group *g, size_t ng,
                        const sparse_atom *const *atoms, const size_t *natoms,
                        const sparse_learn_params *p, double *trace, int *iters_done);

/* Diagnostics of the u-step (for tests): runs the first `iters` Bregman iterations like
 * sisri_sparse_basis_update and returns, for the last of them, the right-hand side it solved for
 * (rhs, n * len) and the solution u (n * len).  d is not modified. */
int sisri_sparse_basis_update_ustep(const sparse_dict *d, const sparse_group *g, size_t ng,
                              const sparse_atom *const *atoms, const size_t *natoms,
                              const sparse_learn_params *p, int iters, double *rhs, double *u);

/* Every basis to unit L2 norm, the weights of its activations multiplied by its old norm:
 * the reconstruction is unchanged (up to rounding).  A zero basis becomes the constant
 * 1/sqrt(len) and its weights 0 (it contributed nothing and still does not).  nsig signals.
 * This is the dictionary's scale convention at the end of sisri_sparse_learn (the codec's). */
void sisri_sparse_normalise(sparse_dict *d, sparse_atom *const *atoms, const size_t *natoms,
                      size_t nsig);

/* The amplitude normalisation of the alternation, which never increases Eq. 4 (up to
 * rounding).  Basis i -> r_i b_i and its weights -> w / r_i keep the reconstruction; of Eq. 4
 * only mu1 W_i / r + mu2 Phi_i r changes (W_i: the sum of basis i's weights over all
 * activations, Phi_i = |F b_i|_1 at scale 1), so per basis:
 *   - mu1 W_i > 0 and mu2 Phi_i > 0: r_i = sqrt(mu1 W_i / (mu2 Phi_i)), the minimiser (it
 *     balances mu1 W_i = mu2 Phi_i; AM-GM: 2 sqrt(mu1 W_i mu2 Phi_i) <= mu1 W_i + mu2 Phi_i).
 *     This pins each basis's amplitude to a finite, positive value, which is what the
 *     paper's "normalize the basis function in amplitude" is for (no trivial solution with b
 *     growing and a shrinking, or the reverse);
 *   - otherwise (unused basis, mu1 = 0 or mu2 = 0: Eq. 4 does not fix the scale, or pushes
 *     it to 0 or infinity) unit L2 norm if that does not increase the two terms, else the
 *     basis is left as it is;
 *   - a zero basis stays zero and its weights become 0 (which only lowers mu1 |a|_1); it
 *     is no longer used by OMP (the final sisri_sparse_normalise makes it the constant).
 * The bases are then NOT unit norm.  nsig signals (all of the groups, as in sisri_sparse_learn);
 * pad as in the params.  Returns SISR_OK, SISR_E_PARAM or SISR_E_NOMEM. */
int sisri_sparse_balance(sparse_dict *d, sparse_atom *const *atoms, const size_t *natoms,
                   size_t nsig, double mu1, double mu2, int pad);

/* The activation solver of the alternation, with the signature of sisri_sparse_omp_batch (pass
 * sisri_sparse_omp_batch, or use sparse_learn_omp below). */
typedef int (*sparse_activation_fn)(const sparse_dict *d, const double *S, size_t m, size_t n,
                                    const sparse_omp_params *p, sparse_atom **atoms,
                                    size_t *natoms, double *residual);

/* Per alternation: Eq. 4 after the activations, after the basis update, after the
 * normalisation (non-increasing: see sisri_sparse_learn; the report lets a caller check). */
typedef struct {
    int iter; /* 0-based */
    sparse_objective_terms after_activations, after_basis, after_normalise;
    int bregman_iters;
    /* Eq. 4 with the activations the solver proposed (every group), before the choice
     * against the previous activations; equal to after_activations at iteration 0 */
    sparse_objective_terms proposed;
    size_t groups_kept;  /* groups whose previous activations were kept (better Eq. 4) */
    int basis_rejected;  /* 1: the basis update raised Eq. 4 and was undone */
    /* in the last alternation's report only (last = 1): Eq. 4 of what sisri_sparse_learn returns,
     * after the final unit-norm normalisation (outside the monotonicity claim) */
    int last;
    sparse_objective_terms final_unit;
} sparse_learn_report;

/* Return nonzero to stop (sisri_sparse_learn then returns SISR_E_INTERRUPTED). */
typedef int (*sparse_learn_report_fn)(void *ctx, const sparse_learn_report *r);

/* Dictionary learning: random initialisation (xorshift64* from p->seed, unit-norm bases),
 * then p->iterations alternations of
 *   1. activations: `solve` proposes new activations for every group (with mu1 = p->mu1 in
 *      its params, so that sisri_sparse_omp_batch charges for the weights); each group then keeps
 *      the better, by Eq. 4 under the current bases, of the proposal and its previous
 *      activations (the groups' terms of Eq. 4 are separate, so the choice is per group).
 *      The first alternation has no previous activations and takes the proposal;
 *   2. basis update (sisri_sparse_basis_update); undone if it raised Eq. 4 (a truncated Split
 *      Bregman run is not guaranteed to descend, though in the tests it always does);
 *   3. amplitude normalisation by sisri_sparse_balance;
 * the objective reported after each through `report` (may be NULL).
 *
 * Monotonicity: every stage is a descent step of Eq. 4 by construction (the activation
 * step cannot end above the previous activations, which are feasible; the basis update is
 * kept only if it descends; the balanced rescale minimises Eq. 4 over the bases' scales,
 * all else fixed), so the alternation is a true block coordinate descent: Eq. 4 after each
 * stage is non-increasing from the first after_activations on, up to rounding (the
 * rescale keeps the reconstruction only to rounding, ~1e-16 relative).  The greedy solver
 * need not minimise its subproblem for this: it only has to propose.
 *
 * Scale: during learning the bases have the scales chosen by sisri_sparse_balance (not unit
 * norm).  After the last alternation, outside the monotonicity claim, the dictionary is
 * normalised to unit L2 norm per basis (sisri_sparse_normalise, weights rescaled: the
 * reconstruction is unchanged, mu1 |a|_1 + mu2 |F b|_1 is not); that is the convention
 * of the returned dictionary, and its Eq. 4 is in the last report's final_unit.
 *
 * dict_out->b is malloc'ed (caller frees).  If atoms_out is not NULL, atoms_out[j] and
 * natoms_out[j] (arrays of the total number of signals) receive the final activations,
 * consistent with the final (unit-norm) dictionary; each atoms_out[j] malloc'ed.
 * Deterministic for given inputs and solver.  Set max_atoms, target_rms or mu1 > 0: with
 * none, OMP fits every signal down to nothing. */
int sisri_sparse_learn(const sparse_group *g, size_t ng, const sparse_learn_params *p,
                 sparse_activation_fn solve, sparse_learn_report_fn report, void *ctx,
                 sparse_dict *dict_out, sparse_atom **atoms_out, size_t *natoms_out);

/* The paper's alternation: activations by coherent batch OMP (lib/compress/sparse_omp.c).  Inline so
 * that including this header does not pull sisri_sparse_omp_batch into a program not calling it. */
static inline int sparse_learn_omp(const sparse_group *g, size_t ng,
                                   const sparse_learn_params *p, sparse_learn_report_fn report,
                                   void *ctx, sparse_dict *dict_out, sparse_atom **atoms_out,
                                   size_t *natoms_out)
{
    return sisri_sparse_learn(g, ng, p, sisri_sparse_omp_batch, report, ctx, dict_out, atoms_out,
                        natoms_out);
}

#endif
