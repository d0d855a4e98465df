# Press line HMI: an LVGL-style 800x480 industrial panel; machine data is shown, not operable.
name: hmi
title: PressLine
device_class: hmi
icon: factory
state: {running: false, pump: false, speed: 40, temp_limit: 80, alarms: 0, mode_auto: false, saved: false, operator: ""}
start: overview
templates:
  tabs: &tabs
    id: tabs
    kind: tabbar
    tabs:
      - {text: Overview, icon: gauge, action: {handler: nav.overview, lines: 2, goto: overview, replace: true}}
      - {text: Control, icon: settings, action: {handler: nav.control, lines: 2, goto: control, replace: true}}
      - {text: Alarms, icon: bell, action: {handler: nav.alarms, lines: 2, goto: alarms, replace: true}}
      - {text: Service, icon: factory, action: {handler: nav.service, lines: 2, goto: service, replace: true}}
screens:
  - id: overview
    title: Press line 3
    enter_lines: 8
    widgets:
      - {id: temp, kind: text, text: "Oil temp 64 C", box: [24, 80, 380, 120]}
      - {id: pressure, kind: text, text: "Pressure 182 bar", box: [24, 130, 380, 170]}
      - {id: cycles, kind: text, text: "Cycles 12840", box: [24, 180, 380, 220]}
      - {id: state_text, kind: text, text: "Speed {speed} %", box: [24, 230, 380, 270]}
      - {id: machine, kind: image, icon: factory, box: [420, 80, 776, 300]}
      - {id: main_switch, kind: switch, text: Run, bind: running, box: [672, 330, 800, 380],
         action: {lines: 4, guard: "running", then_lines: 3, else: {lines: 2}}}
      - *tabs
  - id: control
    title: Control
    enter_lines: 6
    widgets:
      - {id: speed, kind: slider, text: Speed, bind: speed, min: 0, max: 100, box: [24, 80, 500, 150],
         action: {lines: 3, guard: "speed > 90", then_lines: 2, else: {lines: 1}}}
      - {id: pump, kind: switch, text: Hydraulic pump, bind: pump, box: [24, 170, 500, 220],
         action: {lines: 3, guard: "pump", then_lines: 2, else: {lines: 2}}}
      - {id: auto, kind: checkbox, text: Automatic mode, bind: mode_auto, box: [24, 240, 500, 290]}
      - id: apply
        kind: button
        text: Apply
        box: [540, 100, 776, 170]
        action: {lines: 5, guard: "pump and speed > 0", set: {saved: true}, then_lines: 3, else: {lines: 2, goto: interlock}}
      - {id: recipe_btn, kind: button, text: Recipes, box: [540, 200, 776, 270], action: {lines: 2, goto: recipes}}
      - *tabs
  - id: interlock
    title: Interlock active
    modal: true
    enter_lines: 2
    widgets:
      - {id: il_text, kind: text, text: "Start the pump first"}
      - {id: il_ok, kind: button, text: OK, action: {lines: 1, back: true}}
  - id: recipes
    title: Recipes
    back_button: true
    enter_lines: 4
    widgets:
      - id: recipe_list
        kind: list
        row_height: 110
        rows: ["A-100 steel 2 mm", "A-120 steel 3 mm", "B-200 alu 1 mm", "B-210 alu 2 mm", "C-300 copper",
               "D-400 brass", "E-500 test"]
        row_action: {handler: recipes.load, lines: 4, guard: "not running", set: {speed: "item + 30"}, back: true,
                     then_lines: 2, else: {lines: 3}}
  - id: alarms
    title: Alarms
    enter_lines: 5
    widgets:
      - {id: alarm_count, kind: text, text: "{alarms} active alarms", box: [24, 76, 500, 116]}
      - id: alarm_list
        kind: list
        box: [0, 120, 800, 416]
        row_height: 100
        rows: ["E12 oil level low", "W07 filter due", "E03 door open", "W15 lube cycle", "I01 shift start", "W22 temp rising"]
        row_action: {handler: alarms.ack, lines: 3, guard: "alarms > 0", set: {alarms: "alarms - 1"}, then_lines: 1, else: {lines: 1}}
      - {id: ack_all, kind: button, text: Ack all, box: [600, 72, 776, 118], action: {lines: 2, set: {alarms: 0}}}
      - *tabs
  - id: service
    title: Service
    enter_lines: 5
    widgets:
      - {id: op_label, kind: text, text: Operator ID, box: [24, 80, 300, 120]}
      - {id: op, kind: input, text: Operator, bind: operator, sample: "op7", box: [24, 130, 400, 190]}
      - {id: limit, kind: slider, text: Temp limit, bind: temp_limit, min: 50, max: 120, box: [24, 210, 500, 280]}
      - id: login_service
        kind: button
        text: Service login
        box: [540, 130, 776, 190]
        action: {lines: 4, guard: "operator != \"\"", goto: diagnostics, then_lines: 2, else: {lines: 2}}
      - *tabs
  - id: diagnostics
    title: Diagnostics
    back_button: true
    enter_lines: 6
    widgets:
      - {id: d_hours, kind: text, text: "Run hours 8812", box: [24, 80, 400, 120]}
      - {id: d_fw, kind: text, text: "Firmware 2.4.1", box: [24, 130, 400, 170]}
      - {id: d_img, kind: image, icon: gauge, box: [440, 80, 776, 260]}
      - id: d_test
        kind: button
        text: Self test
        box: [24, 200, 300, 260]
        action: {lines: 5, guard: "not running", set: {alarms: "alarms + 1"}, then_lines: 3, else: {lines: 2}}
      - {id: d_reset, kind: button, text: Reset counters, box: [24, 280, 300, 340], action: {lines: 3}}
crashes:
  - {id: crash_auto_apply, screen: control, widget: apply, when: "mode_auto and pump and speed == 100"}
  - {id: crash_selftest_limit, screen: diagnostics, widget: d_test, when: "temp_limit == 120"}
