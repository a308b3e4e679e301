#!/usr/bin/env python3
"""A minimal textile.v1.QueryService client in Python (Debian's python3-grpcio).

The stubs come from proto/textile/v1/query.proto; the build writes them to build/python
(protoc --python_out with grpc_python_plugin), so:

    PYTHONPATH=build/python python3 query/tools/search_example.py --server 127.0.0.1:50051 --id s001

prints the k most similar stored samples, their distances and the rotation between query and
match; --image FILE uploads a PNG or TIFF instead of naming a stored sample.
"""
import argparse
import sys

import grpc

from textile.v1 import query_pb2, query_pb2_grpc


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--server", required=True, help="HOST:PORT of textile-query-server")
    query = parser.add_mutually_exclusive_group(required=True)
    query.add_argument("--id", help="a stored sample id")
    query.add_argument("--image", help="a plain image file (PNG or TIFF)")
    parser.add_argument("--method", default="", help="e.g. gabor (default: the fused ranking)")
    parser.add_argument("--data", default="", help="albedo | normal | gradient")
    parser.add_argument("--fusion", default="",
                        help='fused ranking "TABLE[:WEIGHT],...", e.g. gabor/albedo,leung_malik/albedo~centred:2')
    parser.add_argument("--k", type=int, default=10)
    args = parser.parse_args()

    request = query_pb2.SearchRequest(method=args.method, data=args.data, k=args.k,
                                      fusion=args.fusion)
    if args.id:
        request.sample_id = args.id
    else:
        with open(args.image, "rb") as f:
            request.image = f.read()

    with grpc.insecure_channel(args.server) as channel:
        stub = query_pb2_grpc.QueryServiceStub(channel)
        try:
            response = stub.Search(request, timeout=30)
        except grpc.RpcError as e:
            print(f"search failed: {e.code().name}: {e.details()}", file=sys.stderr)
            return 1
    print(f"{response.method} {response.data}: {len(response.matches)} matches "
          f"({response.stats.search_ms:.1f} ms)")
    for rank, m in enumerate(response.matches, 1):
        print(f"{rank:3d}  {m.id:24s} {m.class_name:16s} distance {m.distance:.6g}  "
              f"rotation {m.rotation_deg:+.1f} deg")
        for d in m.method_distances:
            table = f"{d.method}/{d.data}" + (f"~{d.transform}" if d.transform else "")
            print(f"       {table}: {d.distance:.4g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
