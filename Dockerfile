# LunarBeam image: slim Python, non-root, numba kernels compiled at build time. It runs the
# service (the default command), `lunarbeam worker` and `dask scheduler` alike: one version of
# LunarBeam and dask on every process of a cluster.
FROM python:3.11-slim

ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    NUMBA_CACHE_DIR=/home/lunarbeam/.cache/numba \
    LUNARBEAM_DATABASE_URL=sqlite:////data/lunarbeam.db

RUN useradd --create-home --uid 1000 lunarbeam && mkdir /data && chown lunarbeam /data
WORKDIR /app
COPY pyproject.toml README.md ./
COPY service ./service
COPY workers ./workers
COPY migrations ./migrations
RUN pip install .

USER lunarbeam
# Compile every numba kernel once, into the image: containers of this image (the service and
# `lunarbeam worker` alike) load them instead of compiling.
RUN lunarbeam compile

VOLUME ["/data"]
EXPOSE 8000
# On all interfaces `serve` refuses to start with auth off: run with LUNARBEAM_AUTH=required
# (or LUNARBEAM_ALLOW_OPEN_NETWORK=true where that is meant).
CMD ["lunarbeam", "serve", "--host", "0.0.0.0", "--port", "8000"]
