# Prometheus scrape configuration for the three textile servers (docs/operations.md, "Metrics").
# Start each with --metrics-listen on the ports below, e.g.
#   textile-query-server  --db STORE --listen 127.0.0.1:50051 --metrics-listen 127.0.0.1:9101
#   textile-render-server --db STORE --listen 127.0.0.1:50052 --metrics-listen 127.0.0.1:9102
#   textile-web --query 127.0.0.1:50051 --render 127.0.0.1:50052 --listen 127.0.0.1:8080 \
#     --metrics-listen 127.0.0.1:9103
# then: prometheus --config.file=deploy/prometheus.yml (check it: promtool check config ...).
global:
  scrape_interval: 15s
  evaluation_interval: 15s

scrape_configs:
  - job_name: textile-query
    static_configs:
      - targets: ["127.0.0.1:9101"]
  - job_name: textile-render
    static_configs:
      - targets: ["127.0.0.1:9102"]
  - job_name: textile-web
    static_configs:
      - targets: ["127.0.0.1:9103"]
