# The minimal stack of issue #2: a recorder, a walking-provision talker and a listener.
name: minimal
search_paths: ["${build_dir}/examples", "${build_dir}/orchestration/cli"]
services:
  - name: recorder
    executable: felis
    managed: false
    args: [record, -o, "${run_dir}/minimal.mcap"]
    restart: {policy: on-failure}
  - name: provision_talker
    executable: felis_example_talker
    depends_on: [recorder]
  - name: provision_listener
    executable: felis_example_listener
    depends_on: [provision_talker]
