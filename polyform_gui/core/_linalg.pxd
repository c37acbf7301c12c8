# cython: language_level=3
# The engine's linear algebra, for compiled callers to cimport: plain C loops in a fixed
# order, no BLAS or LAPACK, so that every CPU gives the same bits (`_linalg`'s
# docstring). Matrices are row-major (C order) doubles given as a pointer to their first
# value; none needs the GIL, allocates or raises.

# x[0] y[0] + x[sx] y[sy] + ..., added left to right from 0.0
cdef double dot(const double* x, Py_ssize_t sx, const double* y, Py_ssize_t sy,
                Py_ssize_t n) noexcept nogil

# a (n x n): its upper triangle (diagonal included) becomes U with A = U^T U, read from
# A's upper triangle; the lower triangle is left alone. 0, or k >= 1: the k-th leading
# minor is not positive definite (or not finite).
cdef int chol_factor(double* a, Py_ssize_t n) noexcept nogil
# b (n) becomes the solution of U^T U x = b, U from chol_factor
cdef void chol_solve(const double* u, Py_ssize_t n, double* b) noexcept nogil
# u (n x n, U from chol_factor) becomes inv(U^T U), both triangles, symmetric to the
# bit; row: n doubles of scratch. 0, or k >= 1: U's k-th diagonal entry is 0.
cdef int chol_inverse(double* u, Py_ssize_t n, double* row) noexcept nogil
# the diagonal 3 x 3 blocks of inv(U^T U) (n = 3 m) into out (m, 3, 3); u's upper
# triangle is overwritten with inv(U). row: n doubles of scratch. Status as chol_inverse.
cdef int chol_inverse_blocks(double* u, Py_ssize_t n, double* out, double* row) noexcept nogil

# A x = B by Gaussian elimination with partial pivoting (the first largest |pivot|):
# a (n x n) is overwritten with its LU factors, b (n x nrhs) with the solution.
# 0, or k >= 1: the k-th pivot is exactly zero (A singular; b is then undefined).
cdef int lu_solve(double* a, Py_ssize_t n, double* b, Py_ssize_t nrhs) noexcept nogil
# the same for one 3 x 3 A whose rows are row_stride apart, A left as it is
cdef int solve3(const double* a, Py_ssize_t row_stride, double* b,
                Py_ssize_t nrhs) noexcept nogil

# The least-squares solution of minimal norm of A x = b, A (m x n, n <= 8) in COLUMN-major
# order (column j at a + j m), by one-sided Jacobi SVD: singular values at most
# rcond * the largest count as 0 (numpy's lstsq's rule). a and b are overwritten; x
# (n) is the answer. Returns the rank, or -1 when the rotations did not converge.
cdef int lstsq(double* a, Py_ssize_t m, Py_ssize_t n, double* b, double rcond,
               double* x) noexcept nogil
