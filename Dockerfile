# The vlmppi operator console as a service: MuJoCo sim (headless EGL), API + page on 8000, viser on 8080.
FROM python:3.11-slim

RUN apt-get update \
 && apt-get install -y --no-install-recommends libegl1 libgl1 libgl1-mesa-dri libosmesa6 make \
 && rm -rf /var/lib/apt/lists/*
RUN pip install --no-cache-dir uv

WORKDIR /app
COPY pyproject.toml README.md ./
COPY backend ./backend
COPY config ./config
COPY scenes ./scenes
COPY frontend ./frontend
COPY shared ./shared
# EXTRAS="[ray]" builds the image the compose `ray` profile runs (head, workers, campaign)
ARG EXTRAS=""
RUN uv pip install --system --no-cache -e ".${EXTRAS}"

ENV MUJOCO_GL=egl \
    XDG_CACHE_HOME=/cache \
    VLMPPI_RECORD__DIR=/runs \
    PYTHONUNBUFFERED=1
# the ESDF cache; the flight records (MCAP), which outlive the container
VOLUME ["/cache", "/runs"]
EXPOSE 8000 8080
# Bound to all interfaces inside the container: control calls then need VLMPPI_TOKEN (set it in compose).
CMD ["vlmppi", "serve", "--host", "0.0.0.0", "--port", "8000", "--viser-port", "8080"]
