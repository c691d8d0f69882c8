"""One BLAS thread for the slab model (pavement.rigid.blas_threads): the limit holds inside
the block and nested blocks, and the caller's setting comes back after."""

from threadpoolctl import threadpool_info, threadpool_limits

from pavement.rigid.blas_threads import one_blas_thread


def blas_threads():
    return {
        lib["filepath"]: lib["num_threads"]
        for lib in threadpool_info()
        if lib["user_api"] == "blas"
    }


def test_the_block_limits_to_one_and_gives_the_callers_setting_back():
    with threadpool_limits(2, user_api="blas"):
        before = blas_threads()
        assert before and set(before.values()) == {2}
        with one_blas_thread():
            assert set(blas_threads().values()) == {1}
            with one_blas_thread():
                assert set(blas_threads().values()) == {1}
            assert set(blas_threads().values()) == {1}  # the outer block still holds
        assert blas_threads() == before
